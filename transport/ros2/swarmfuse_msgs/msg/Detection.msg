# One detection made by the sender of the Broadcast (it is the observer): the
# target's position in the sender's yaw-aligned body frame.
# Mirrors swarmfuse_msgs::msg::dds_::Detection_ in transport/swarmfuse_msgs.idl.
float32 dt          # s, stamp - Broadcast.t
float32[3] p        # m
float32[6] cov      # m^2, upper triangle: xx xy xz yy yz zz
int16 target        # drone id, or -1: a drone, unknown which
