/* An independent DDS peer built with Cyclone DDS (one of ROS 2's own
 * middlewares) from confgate's IDL with ROS 2 type names: it publishes
 * detections on rt/<ns>/detections as a ROS 2 camera node would, subscribes
 * to rt/<ns>/heading_command, and checks every command it gets back.
 * Usage: cyclone_peer DOMAIN NAMESPACE COUNT RATE_HZ [bad|huge|first_bad]
 *   bad: every 10th frame has one defect in turn (NaN, area, centre, stamps, sequence, aspect);
 *   huge: predictions 10, 10, 10, then +-1e308 (issue 9, finding 1: these EXECUTEd);
 *   first_bad: the first frame has a NaN centre (issue 9, finding 2: a heading out of nowhere).
 * With "bad", frame i with i % 10 == 5 carries one defect, in turn: NaN cx,
 * area 0, area 2, cx 5, stamp 10 s ahead, stamp 0.3 s back, a repeated
 * sequence number, aspect ratio -1 (the gate must reject each).
 * Prints one JSON line; exits 0 when >= 90% of the good frames' commands came
 * back and every command was valid. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "confgate_msgs/msg/Detection.h"
#include "confgate_msgs/msg/HeadingCommand.h"
#include "dds/dds.h"

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

int main(int argc, char** argv) {
  const char* mode = argc == 6 ? argv[5] : "";
  if (argc != 5 &&
      !(argc == 6 && (strcmp(mode, "bad") == 0 || strcmp(mode, "huge") == 0 || strcmp(mode, "first_bad") == 0))) {
    fprintf(stderr, "usage: %s DOMAIN NAMESPACE COUNT RATE_HZ [bad|huge|first_bad]\n", argv[0]);
    return 2;
  }
  const int bad_mode = strcmp(mode, "bad") == 0, huge_mode = strcmp(mode, "huge") == 0,
            first_bad_mode = strcmp(mode, "first_bad") == 0;
  int bad_sent = 0, rejected_holds = 0, executes = 0, no_command = 0;
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char* ns = argv[2];
  const int count = atoi(argv[3]);
  const double rate = atof(argv[4]);
  char detections_topic[256], commands_topic[256];
  snprintf(detections_topic, sizeof detections_topic, "rt/%s/detections", ns);
  snprintf(commands_topic, sizeof commands_topic, "rt/%s/heading_command", ns);

  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  const dds_entity_t det_topic =
      dds_create_topic(participant, &confgate_msgs_msg_dds__Detection__desc, detections_topic, NULL, NULL);
  const dds_entity_t cmd_topic =
      dds_create_topic(participant, &confgate_msgs_msg_dds__HeadingCommand__desc, commands_topic, NULL, NULL);

  /* ROS 2 sensor-data QoS, plus the deadline and liveliness confgate requests. */
  dds_qos_t* wq = dds_create_qos();
  dds_qset_reliability(wq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(wq, DDS_HISTORY_KEEP_LAST, 5);
  dds_qset_deadline(wq, DDS_MSECS(500));
  dds_qset_liveliness(wq, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  const dds_entity_t writer = dds_create_writer(participant, det_topic, wq, NULL);
  /* ROS 2 default QoS for the commands; requested deadline/lease >= what the gate offers. */
  dds_qos_t* rq = dds_create_qos();
  dds_qset_reliability(rq, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(rq, DDS_HISTORY_KEEP_LAST, 1000);
  dds_qset_deadline(rq, DDS_SECS(1));
  dds_qset_liveliness(rq, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(2));
  const dds_entity_t reader = dds_create_reader(participant, cmd_topic, rq, NULL);
  if (writer < 0 || reader < 0) {
    fprintf(stderr, "cannot create writer/reader\n");
    return 2;
  }

  /* Wait (up to 10 s) until the gate has matched both endpoints. */
  for (int i = 0; i < 200; ++i) {
    dds_publication_matched_status_t pub;
    dds_subscription_matched_status_t sub;
    dds_get_publication_matched_status(writer, &pub);
    dds_get_subscription_matched_status(reader, &sub);
    if (pub.current_count > 0 && sub.current_count > 0) break;
    dds_sleepfor(DDS_MSECS(50));
  }

  double* latency = calloc((size_t)count + 1, sizeof(double));
  char* seen = calloc((size_t)count + 2, 1);
  int received = 0, invalid = 0, latencies = 0;
  double* stamps = calloc((size_t)count + 2, sizeof(double));

  void* samples[64];
  dds_sample_info_t infos[64];
  const double period = 1.0 / rate;
  double next = wall_now();
  const int total_wait = (int)(1.5 * rate);
  for (int i = 0; i < count + total_wait; ++i) {
    if (i < count) {
      confgate_msgs_msg_dds__Detection_ d;
      memset(&d, 0, sizeof d);
      const double now = wall_now();
      stamps[i + 1] = now;
      d.header.stamp.sec = (int32_t)floor(now);
      d.header.stamp.nanosec = (uint32_t)((now - floor(now)) * 1e9);
      d.header.frame_id = "cyclone_peer/camera";
      d.stream_id = (char*)ns;
      d.sequence_number = (uint64_t)(i + 1);
      d.cx = 0.5 + 0.1 * sin(i / 30.0);
      d.cy = 0.5;
      d.area = 0.05;
      d.aspect_ratio = 0.8;
      d.score = 0.9;
      d.image_width = 640;
      d.image_height = 640;
      d.prediction = 90.0 + 2.0 * sin(i / 40.0);
      d.has_prediction = true;
      d.ground_truth = d.prediction;
      if (huge_mode && i >= 3) d.prediction = (i % 2) ? 1e308 : -1e308;
      if (first_bad_mode && i == 0) {
        d.cx = NAN;
        ++bad_sent;
      }
      if (bad_mode && i % 10 == 5) {
        const double ahead = now + 10.0, back = now - 0.3; /* behind the last stamp, younger than the age limit */
        switch ((i / 10) % 8) {
          case 0:
            d.cx = NAN;
            break;
          case 1:
            d.area = 0.0;
            break;
          case 2:
            d.area = 2.0;
            break;
          case 3:
            d.cx = 5.0;
            break;
          case 4:
            d.header.stamp.sec = (int32_t)floor(ahead);
            break;
          case 5:
            d.header.stamp.sec = (int32_t)floor(back);
            d.header.stamp.nanosec = (uint32_t)((back - floor(back)) * 1e9);
            break;
          case 6:
            d.sequence_number = (uint64_t)i;
            break; /* the previous frame's */
          default:
            d.aspect_ratio = -1.0;
            break;
        }
        ++bad_sent;
      }
      dds_write(writer, &d);
    }
    samples[0] = NULL;
    const int n = dds_take(reader, samples, infos, 64, 64);
    for (int k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const confgate_msgs_msg_dds__HeadingCommand_* c = samples[k];
      /* A command has a heading in [-180, 180), except when the gate says it has none to apply. */
      const int no_heading = c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_NO_COMMAND_YET &&
                             c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD && isnan(c->heading);
      const int ok = (no_heading || (isfinite(c->heading) && c->heading >= -180.0 && c->heading < 180.0)) &&
                     strcmp(c->stream_id, ns) == 0 &&
                     (c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_EXECUTE ||
                      c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_HOLD ||
                      c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_SAFE) &&
                     c->reason <= confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_DEBOUNCING &&
                     c->sequence_number <= (uint64_t)count;
      if (!ok) {
        ++invalid;
        continue;
      }
      if (no_heading) ++no_command;
      if (c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_EXECUTE) ++executes;
      /* Commands that answer no new detection repeat the last sequence number. */
      if (c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_REJECTED_INPUT) ++rejected_holds;
      if (c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_REJECTED_INPUT ||
          c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_STALE ||
          c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_PLUGIN_TIMEOUT || no_heading)
        continue;
      if (!seen[c->sequence_number]) {
        seen[c->sequence_number] = 1;
        ++received;
        const double stamp = c->header.stamp.sec + c->header.stamp.nanosec * 1e-9;
        if (fabs(stamp - stamps[c->sequence_number]) < 1e-6) latency[latencies++] = (wall_now() - stamp) * 1e3;
      }
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    next += period;
    const double sleep = next - wall_now();
    if (sleep > 0) dds_sleepfor((dds_duration_t)(sleep * 1e9));
  }
  qsort(latency, (size_t)latencies, sizeof(double), compare);
  printf(
      "{\"sent\": %d, \"bad_sent\": %d, \"received\": %d, \"invalid\": %d, \"rejected_holds\": %d, "
      "\"executes\": %d, \"no_command\": %d, \"latency_ms_p50\": %.4f, \"latency_ms_p99\": %.4f}\n",
      count, bad_sent, received, invalid, rejected_holds, executes, no_command,
      latencies ? latency[latencies / 2] : -1.0, latencies ? latency[(int)(0.99 * (latencies - 1))] : -1.0);
  dds_delete(participant);
  return (invalid == 0 && (huge_mode || received >= 0.9 * (count - bad_sent))) ? 0 : 1;
}
