# One broadcast of one drone on /swarmfuse/broadcast (DDS: rt/swarmfuse/broadcast):
# its latest VIO sample (flags bit 0) and the ranges, detections and heights it
# measured since its previous broadcast. Mirrors swarmfuse_msgs::msg::dds_::Broadcast_ in
# transport/swarmfuse_msgs.idl; QoS best effort, volatile (docs/nodes.md).
float64 t           # s, stamp of the VIO sample (or of the newest measurement)
uint32 seq          # per sender, +1 per broadcast; restarts at 0 with the node
uint16 sender
uint8 flags         # bit 0: the VIO fields hold a sample
float32[3] p        # m, VIO position in the sender's VIO frame
float32[4] q        # x y z w, VIO attitude (vio <- body)
float32[3] v        # m/s, VIO velocity
UwbRange[] ranges
Detection[] detections
Height[] heights
