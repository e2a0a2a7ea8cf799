# Health and counters of one gated stream (topic <ns>/gate_status).
uint8 OK=0
uint8 STALE=1
uint8 ERROR=2
std_msgs/Header header
string stream_id
uint8 health               # OK, STALE (no fresh detection) or ERROR
uint64 executed
uint64 held
uint64 rejected            # invalid samples, counted and dropped
uint64 stale               # status periods spent stale
string last_error
