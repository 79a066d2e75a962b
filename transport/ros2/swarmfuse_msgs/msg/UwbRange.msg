# One UWB range that the sender of the Broadcast initiated (it is `from`).
# Mirrors swarmfuse_msgs::msg::dds_::UwbRange_ in transport/swarmfuse_msgs.idl.
float32 dt          # s, stamp - Broadcast.t
float32 range_m     # m, as measured, before calibration
float32 std_m       # m; <= 0: unknown (the receiver's default applies)
uint16 to           # the other drone
uint8 from_antenna
uint8 to_antenna
