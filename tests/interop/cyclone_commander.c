/* A foreign "gate" built with Cyclone DDS: it publishes HeadingCommand on
 * rt/<ns>/heading_command (ROS 2 default QoS) to a confgate consumer, first
 * FRESH well-formed EXECUTEs, then for HOLD_S seconds only commands that must
 * not keep a vehicle alive, in turn: NaN heading, heading 400, unknown action,
 * unknown reason, STALE hold, REJECTED_INPUT hold, PLUGIN_TIMEOUT hold,
 * NO_COMMAND_YET with a NaN heading; then, if asked, one SAFE command.
 * Usage: cyclone_commander DOMAIN NAMESPACE FRESH HOLD_S RATE_HZ [safe] [xcdr2]
 *   xcdr2: the writer offers XCDR2 only (as other vendors and appendable types do).
 * Prints {"fresh_sent", "malformed_sent", "non_fresh_sent", "safe_sent"}. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "confgate_msgs/msg/HeadingCommand.h"
#include "dds/dds.h"

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

int main(int argc, char** argv) {
  if (argc < 6 || argc > 8) {
    fprintf(stderr, "usage: %s DOMAIN NAMESPACE FRESH HOLD_S RATE_HZ [safe] [xcdr2]\n", argv[0]);
    return 2;
  }
  int send_safe = 0, xcdr2 = 0;
  for (int i = 6; i < argc; ++i) {
    send_safe |= strcmp(argv[i], "safe") == 0;
    xcdr2 |= strcmp(argv[i], "xcdr2") == 0;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char* ns = argv[2];
  const int fresh = atoi(argv[3]);
  const double hold_s = atof(argv[4]), rate = atof(argv[5]);
  char topic_name[256];
  snprintf(topic_name, sizeof topic_name, "rt/%s/heading_command", ns);
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return 2;
  const dds_entity_t topic =
      dds_create_topic(participant, &confgate_msgs_msg_dds__HeadingCommand__desc, topic_name, NULL, NULL);
  dds_qos_t* q = dds_create_qos();
  /* rclcpp's default QoS, exactly: reliable, volatile, keep last 10; deadline
     and liveliness lease infinite (what every stock ROS 2 publisher offers). */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  if (xcdr2) {
    const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 1, xcdr2_only);
  }
  const dds_entity_t writer = dds_create_writer(participant, topic, q, NULL);
  if (writer < 0) return 2;
  for (int i = 0; i < 200; ++i) {
    dds_publication_matched_status_t m;
    dds_get_publication_matched_status(writer, &m);
    if (m.current_count > 0) break;
    dds_sleepfor(DDS_MSECS(50));
  }
  confgate_msgs_msg_dds__HeadingCommand_ c;
  memset(&c, 0, sizeof c);
  c.header.frame_id = "cyclone_commander";
  c.stream_id = (char*)ns;
  c.failed_proxy = "";
  c.policy = "foreign";
  int fresh_sent = 0, malformed = 0, non_fresh = 0, safe_sent = 0;
  const double period = 1.0 / rate;
  double next = wall_now(), hold_until = 0.0;
  for (int i = 0;; ++i) {
    const double now = wall_now();
    c.header.stamp.sec = (int32_t)floor(now);
    c.header.stamp.nanosec = (uint32_t)((now - floor(now)) * 1e9);
    c.heading = 30.0;
    c.prediction = 30.0;
    c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_EXECUTE;
    c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_EXECUTED;
    c.hold_count = 0;
    if (i < fresh) {
      c.sequence_number = (uint64_t)(i + 1);
      ++fresh_sent;
    } else {
      if (hold_until == 0.0) hold_until = now + hold_s;
      if (now >= hold_until) break;
      c.sequence_number = (uint64_t)(fresh + 1 + (i - fresh)); /* new numbers: only the content is wrong */
      switch ((i - fresh) % 8) {
        case 0:
          c.heading = NAN;
          ++malformed;
          break;
        case 1:
          c.heading = 400.0;
          ++malformed;
          break;
        case 2:
          c.action = 7;
          ++malformed;
          break;
        case 3:
          c.reason = 99;
          ++malformed;
          break;
        case 4:
          c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD;
          c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_STALE;
          ++non_fresh;
          break;
        case 5:
          c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD;
          c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_REJECTED_INPUT;
          ++non_fresh;
          break;
        case 6:
          c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD;
          c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_PLUGIN_TIMEOUT;
          ++non_fresh;
          break;
        default:
          c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD;
          c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_NO_COMMAND_YET;
          c.heading = NAN;
          ++non_fresh;
          break;
      }
    }
    dds_write(writer, &c);
    next += period;
    const double sleep = next - wall_now();
    if (sleep > 0) dds_sleepfor((dds_duration_t)(sleep * 1e9));
  }
  if (send_safe) {
    c.action = confgate_msgs_msg_dds__HeadingCommand_Constants_SAFE;
    c.reason = confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_ESCALATED;
    c.heading = 30.0;
    ++c.sequence_number;
    dds_write(writer, &c);
    ++safe_sent;
  }
  dds_sleepfor(DDS_MSECS(300)); /* let reliable delivery finish */
  printf("{\"fresh_sent\": %d, \"malformed_sent\": %d, \"non_fresh_sent\": %d, \"safe_sent\": %d}\n", fresh_sent,
         malformed, non_fresh, safe_sent);
  dds_delete(participant);
  return 0;
}
