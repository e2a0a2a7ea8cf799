# The gate's issued heading for one detection (topic <ns>/heading_command).
# Which detection a command answers: its own for EXECUTE and a proxy HOLD;
# for a REJECTED_INPUT hold, and for the timer-driven commands (a STALE
# hold, PLUGIN_TIMEOUT, the escalated SAFE and its repeats), the last
# accepted detection's stamp and sequence number (before any was
# accepted, the stamp is this host's clock).
uint8 EXECUTE=0
uint8 HOLD=1
uint8 SAFE=2
uint8 REASON_EXECUTED=0
uint8 REASON_PROXY_FAILED=1
uint8 REASON_NOT_READY=2
uint8 REASON_REJECTED_INPUT=3
uint8 REASON_STALE=4
uint8 REASON_PLUGIN_FAULT=5
uint8 REASON_PLUGIN_TIMEOUT=6
uint8 REASON_ESCALATED=7
uint8 REASON_NO_COMMAND_YET=8
uint8 REASON_RECOVERING=9
uint8 REASON_DEBOUNCING=10
uint8 REASON_NO_DETECTION=11
uint8 REASON_NO_HEADING=12
std_msgs/Header header     # stamp = the answered detection's, to the nanosecond (see below)
string stream_id
uint64 sequence_number     # the answered detection's sequence number
float64 heading            # issued command [deg], in [-180, 180); NaN only with no heading to apply (NO_COMMAND_YET)
float64 prediction         # the prediction it was decided on [deg]; NaN when none (stale, rejected, timeout)
uint8 action               # EXECUTE, HOLD or SAFE (run the vehicle's safe behaviour)
uint8 reason               # REASON_*: why this command
uint32 hold_count          # consecutive non-EXECUTE frames, 0 on EXECUTE
string[] proxy_names
float64[] proxy_values     # NaN while a proxy is not ready
string failed_proxy        # ids of the proxies that failed, '|'-separated; nothing else
string policy              # HOLD policy class
