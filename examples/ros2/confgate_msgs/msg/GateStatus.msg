# Health and counters of one gated stream (topic <ns>/gate_status).
uint8 OK=0
uint8 STALE=1
uint8 ERROR=2
uint8 WARN=3
std_msgs/Header header
string stream_id
uint8 health               # OK, STALE (no fresh detection), ERROR (plugin fault or hang), WARN (second input writer, escalation reported)
uint64 executed
uint64 held
uint64 rejected            # invalid samples, counted and dropped
uint64 stale               # status periods spent stale
uint8 last_reason          # HeadingCommand REASON_* of the last command published
bool safe                  # the gate publishes SAFE (escalated) right now
uint64 escalations         # HOLD periods that outlasted the escalation limit
uint32 input_writers       # writers matched on the detection topic (more than one: WARN)
string last_error
