# The gate's issued heading for one detection (topic <ns>/heading_command).
uint8 EXECUTE=0
uint8 HOLD=1
std_msgs/Header header     # stamp = the detection's capture time
string stream_id
uint64 sequence_number     # the detection's sequence number
float64 heading            # issued command [deg], in [-180, 180)
float64 prediction         # the prediction it was decided on [deg]
uint8 action               # EXECUTE or HOLD
uint32 hold_count          # consecutive HOLD frames, 0 on EXECUTE
string[] proxy_names
float64[] proxy_values     # NaN while a proxy is not ready
string failed_proxy        # ids that failed, '|'-separated; empty on EXECUTE
string policy              # HOLD policy class
