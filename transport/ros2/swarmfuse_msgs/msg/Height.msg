# One height over the floor measured by the sender's downward range sensor.
# Mirrors swarmfuse_msgs::msg::dds_::Height_ in transport/swarmfuse_msgs.idl.
float32 dt          # s, stamp - Broadcast.t
float32 range_m     # m
float32 std_m       # m; <= 0: unknown (the receiver's default applies)
