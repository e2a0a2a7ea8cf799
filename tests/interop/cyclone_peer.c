/* An independent DDS peer built with Cyclone DDS (one of ROS 2's own
 * middlewares) from confgate's IDL with ROS 2 type names: it publishes
 * detections on rt/<ns>/detections as a ROS 2 camera node would, subscribes
 * to rt/<ns>/heading_command, and checks every command it gets back.
 * Its QoS are exactly rclcpp's: SensorDataQoS() for the detections (best
 * effort, volatile, keep last 5, deadline and liveliness lease infinite),
 * the default QoS (reliable, volatile, keep last 10) for the commands.
 * It also reads rt/<ns>/gate_status with the default QoS.
 * Usage: cyclone_peer DOMAIN NAMESPACE COUNT RATE_HZ [bad|huge|first_bad] [xcdr2] [vision] [transient_local]
 *        [deadline|deadline_liveliness]
 *   bad: every 10th frame has one defect in turn (NaN, area, centre, stamps, sequence, aspect);
 *   huge: predictions 10, 10, 10, then +-1e308 (issue 9, finding 1: these EXECUTEd);
 *   first_bad: the first frame has a NaN centre (issue 9, finding 2: a heading out of nowhere);
 *   xcdr2: the detection writer offers XCDR2 only (as other vendors and
 *     appendable types do);
 *   flood (with vision): frames with i % 10 == 3 carry 20000 more
 *     distractors (about 8 MB each; the gate must refuse them cheaply);
 *   vision: publish vision_msgs/Detection2DArray on rt/<ns>/detections_2d
 *     instead (640x640 px image; a "person" with a higher score beside the
 *     "ugv" box; every 10th frame, i % 10 == 7, has no "ugv" at all);
 *   wrong_type: confgate Detection messages on rt/<ns>/detections_2d (the
 *     gate there reads Detection2DArray: a type mismatch it must report);
 *   deadline: the detection writer offers a 500 ms deadline;
 *   deadline_liveliness: that and automatic liveliness with a 1 s lease;
 *   transient_local: the command reader requests TRANSIENT_LOCAL durability
 *     (more than the gate's volatile writer offers: it must not match, and
 *     the gate must say so).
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
#include "confgate_msgs/msg/GateStatus.h"
#include "confgate_msgs/msg/HeadingCommand.h"
#include "dds/dds.h"
#include "vision_msgs/msg/Detection2DArray.h"

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static int has_word(int argc, char** argv, const char* word) {
  for (int i = 5; i < argc; ++i)
    if (strcmp(argv[i], word) == 0) return 1;
  return 0;
}

/* A flood frame carries this many extra detections: about 8 MB on the wire. */
#define FLOOD_DETECTIONS 20000

/* One detection of one hypothesis. */
static void set_item(vision_msgs_msg_dds__Detection2D_* item, vision_msgs_msg_dds__ObjectHypothesisWithPose_* hyp,
                     const confgate_msgs_msg_dds__Detection_* d, char* class_id, double score, double x, double y,
                     double size_x, double size_y, char* id) {
  hyp->hypothesis.class_id = class_id;
  hyp->hypothesis.score = score;
  hyp->pose.pose.orientation.w = 1.0;
  item->header = d->header;
  item->results._buffer = hyp;
  item->results._length = item->results._maximum = 1;
  item->bbox.center.position.x = x;
  item->bbox.center.position.y = y;
  item->bbox.size_x = size_x;
  item->bbox.size_y = size_y;
  item->id = id;
}

/* One Detection2DArray: the UGV's box (unless absent) and a distractor; a
 * flood frame adds FLOOD_DETECTIONS more distractors. */
static void write_vision(dds_entity_t writer, const confgate_msgs_msg_dds__Detection_* d, int with_ugv, int flood) {
  const size_t capacity = 2 + (flood ? FLOOD_DETECTIONS : 0);
  vision_msgs_msg_dds__Detection2D_* items = calloc(capacity, sizeof *items);
  vision_msgs_msg_dds__ObjectHypothesisWithPose_* hyp = calloc(capacity, sizeof *hyp);
  if (items == NULL || hyp == NULL) abort();
  const double w = 640.0, h = 640.0;
  const double area_px = d->area * w * h;
  const double size_x = sqrt(area_px / d->aspect_ratio), size_y = d->aspect_ratio * size_x;
  uint32_t n = 0;
  /* A person elsewhere, more confident than the UGV: must not be picked. */
  set_item(&items[n], &hyp[n], d, "person", 0.99, 100.0, 500.0, 40.0, 90.0, "p1");
  ++n;
  if (with_ugv) {
    set_item(&items[n], &hyp[n], d, "ugv", d->score, d->cx * w, d->cy * h, size_x, size_y, "u1");
    ++n;
  }
  for (; flood && n < capacity; ++n)
    set_item(&items[n], &hyp[n], d, "person", 0.9, (double)(n % 640), (double)(n / 640 % 640), 4.0, 4.0, "flood");
  vision_msgs_msg_dds__Detection2DArray_ a;
  memset(&a, 0, sizeof a);
  a.header = d->header;
  a.detections._buffer = items;
  a.detections._length = a.detections._maximum = n;
  dds_write(writer, &a);
  free(items);
  free(hyp);
}

int main(int argc, char** argv) {
  const char* mode = argc >= 6 ? argv[5] : "";
  if (argc < 5) {
    fprintf(stderr, "usage: %s DOMAIN NAMESPACE COUNT RATE_HZ [bad|huge|first_bad] [xcdr2] [vision]\n", argv[0]);
    return 2;
  }
  const int bad_mode = strcmp(mode, "bad") == 0, huge_mode = strcmp(mode, "huge") == 0,
            first_bad_mode = strcmp(mode, "first_bad") == 0;
  const int xcdr2 = has_word(argc, argv, "xcdr2"), vision = has_word(argc, argv, "vision"),
            transient_local = has_word(argc, argv, "transient_local"), wrong_type = has_word(argc, argv, "wrong_type"),
            flood = has_word(argc, argv, "flood");
  int statuses = 0;
  int bad_sent = 0, rejected_holds = 0, executes = 0, no_command = 0, no_detection_holds = 0, absent_sent = 0;
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char* ns = argv[2];
  const int count = atoi(argv[3]);
  const double rate = atof(argv[4]);
  char detections_topic[256], commands_topic[256];
  snprintf(detections_topic, sizeof detections_topic, vision || wrong_type ? "rt/%s/detections_2d" : "rt/%s/detections",
           ns);
  snprintf(commands_topic, sizeof commands_topic, "rt/%s/heading_command", ns);

  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  const dds_entity_t det_topic = dds_create_topic(
      participant, vision ? &vision_msgs_msg_dds__Detection2DArray__desc : &confgate_msgs_msg_dds__Detection__desc,
      detections_topic, NULL, NULL);
  const dds_entity_t cmd_topic =
      dds_create_topic(participant, &confgate_msgs_msg_dds__HeadingCommand__desc, commands_topic, NULL, NULL);

  /* rclcpp::SensorDataQoS(), as rmw_cyclonedds_cpp sets it: deadline,
     lifespan and liveliness lease stay infinite (Cyclone's defaults). */
  dds_qos_t* wq = dds_create_qos();
  dds_qset_reliability(wq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(wq, DDS_DURABILITY_VOLATILE);
  dds_qset_history(wq, DDS_HISTORY_KEEP_LAST, 5);
  if (xcdr2) {
    const dds_data_representation_id_t xcdr2_only[1] = {DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(wq, 1, xcdr2_only);
  }
  /* A publisher that offers a deadline (rclcpp QoS::deadline()), and one that
     also offers automatic liveliness with a finite lease: the gate's reader
     requests neither, so both match. */
  if (has_word(argc, argv, "deadline") || has_word(argc, argv, "deadline_liveliness"))
    dds_qset_deadline(wq, DDS_MSECS(500));
  if (has_word(argc, argv, "deadline_liveliness")) dds_qset_liveliness(wq, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  const dds_entity_t writer = dds_create_writer(participant, det_topic, wq, NULL);
  /* rclcpp's default QoS (rmw_qos_profile_default): reliable, volatile, keep last 10. */
  dds_qos_t* rq = dds_create_qos();
  dds_qset_reliability(rq, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(rq, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(rq, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t reader = dds_create_reader(participant, cmd_topic, rq, NULL);
  char status_topic_name[256];
  snprintf(status_topic_name, sizeof status_topic_name, "rt/%s/gate_status", ns);
  const dds_entity_t status_topic =
      dds_create_topic(participant, &confgate_msgs_msg_dds__GateStatus__desc, status_topic_name, NULL, NULL);
  dds_qset_durability(rq, DDS_DURABILITY_VOLATILE);
  const dds_entity_t status_reader = dds_create_reader(participant, status_topic, rq, NULL);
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
  {
    dds_publication_matched_status_t pub;
    dds_offered_incompatible_qos_status_t incompatible;
    dds_get_publication_matched_status(writer, &pub);
    dds_get_offered_incompatible_qos_status(writer, &incompatible);
    if (pub.current_count == 0)
      fprintf(stderr, "cyclone_peer: no reader matched the detection writer (incompatible QoS %u times, policy %u)\n",
              incompatible.total_count, incompatible.last_policy_id);
  }

  /* The writer's match is this side's view. The gate's reader may match it
     a second or more later (its own side of discovery), and best effort
     drops what it sends before then. The gate's status says when it has:
     wait (up to 3 s) for one naming an input writer, as a stock subscriber
     of the status topic could. */
  int gate_heard_writer = 0;
  {
    dds_publication_matched_status_t pub;
    dds_get_publication_matched_status(writer, &pub);
    void* status_samples[16] = {NULL};
    dds_sample_info_t status_infos[16];
    for (int i = 0; pub.current_count > 0 && !gate_heard_writer && i < 60; ++i) {
      const int n = dds_take(status_reader, status_samples, status_infos, 16, 16);
      for (int k = 0; k < n; ++k) {
        if (!status_infos[k].valid_data) continue;
        ++statuses;
        const confgate_msgs_msg_dds__GateStatus_* st = status_samples[k];
        if (st->input_writers > 0) gate_heard_writer = 1;
      }
      if (n > 0) dds_return_loan(status_reader, status_samples, n);
      status_samples[0] = NULL;
      if (!gate_heard_writer) dds_sleepfor(DDS_MSECS(50));
    }
  }

  double* latency = calloc((size_t)count + 1, sizeof(double));
  char* seen = calloc((size_t)count + 2, 1);
  int received = 0, invalid = 0, latencies = 0;
  double* stamps = calloc((size_t)count + 2, sizeof(double));
  /* The stamps sent, per sequence number, as integers: every command must carry
     the exact header.stamp of the detection whose sequence number it carries. */
  int32_t* sent_sec = calloc((size_t)count + 2, sizeof(int32_t));
  uint32_t* sent_nanosec = calloc((size_t)count + 2, sizeof(uint32_t));
  int stamp_mismatches = 0, stamps_checked = 0;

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
      if (d.sequence_number == (uint64_t)(i + 1)) {
        sent_sec[i + 1] = d.header.stamp.sec;
        sent_nanosec[i + 1] = d.header.stamp.nanosec;
      }
      if (vision) {
        const int with_ugv = i % 10 != 7;
        const int flood_frame = flood && i % 10 == 3;
        if (!with_ugv) ++absent_sent;
        if (flood_frame) ++bad_sent; /* refused whole: no command expected */
        write_vision(writer, &d, with_ugv, flood_frame);
      } else {
        dds_write(writer, &d);
      }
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
                     c->reason <= confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_NO_HEADING &&
                     c->sequence_number <= (uint64_t)count;
      if (!ok) {
        ++invalid;
        continue;
      }
      if (c->sequence_number >= 1) {
        ++stamps_checked;
        /* A Detection2DArray has no sequence number: the gate counts the arrays
         * it decoded, so once a flood frame is refused the numbers shift and the
         * stamp need only be one that was sent. */
        int stamp_sent = c->header.stamp.sec == sent_sec[c->sequence_number] &&
                         c->header.stamp.nanosec == sent_nanosec[c->sequence_number];
        for (int j = 1; flood && !stamp_sent && j <= count; ++j)
          stamp_sent = c->header.stamp.sec == sent_sec[j] && c->header.stamp.nanosec == sent_nanosec[j];
        if (!stamp_sent) {
          if (stamp_mismatches == 0)
            fprintf(stderr, "stamp mismatch: sequence %llu sent %d.%09u, command %d.%09u\n",
                    (unsigned long long)c->sequence_number, sent_sec[c->sequence_number],
                    sent_nanosec[c->sequence_number], c->header.stamp.sec, c->header.stamp.nanosec);
          ++stamp_mismatches;
        }
      }
      if (no_heading) ++no_command;
      if (c->action == confgate_msgs_msg_dds__HeadingCommand_Constants_EXECUTE) ++executes;
      /* Commands that answer no new detection repeat the last sequence number. */
      if (c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_REJECTED_INPUT) ++rejected_holds;
      if (c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_NO_DETECTION) ++no_detection_holds;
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
    samples[0] = NULL;
    const int ns_read = dds_take(status_reader, samples, infos, 64, 64);
    for (int k = 0; k < ns_read; ++k) statuses += infos[k].valid_data;
    if (ns_read > 0) dds_return_loan(status_reader, samples, ns_read);
    next += period;
    const double sleep = next - wall_now();
    if (sleep > 0) dds_sleepfor((dds_duration_t)(sleep * 1e9));
  }
  qsort(latency, (size_t)latencies, sizeof(double), compare);
  printf(
      "{\"sent\": %d, \"bad_sent\": %d, \"received\": %d, \"invalid\": %d, \"rejected_holds\": %d, "
      "\"executes\": %d, \"no_command\": %d, \"no_detection_holds\": %d, \"absent_sent\": %d, \"statuses\": %d, "
      "\"latency_ms_p50\": %.4f, \"latency_ms_p99\": %.4f, \"gate_heard_writer\": %s, "
      "\"stamps_checked\": %d, \"stamp_mismatches\": %d}\n",
      count, bad_sent, received, invalid, rejected_holds, executes, no_command, no_detection_holds, absent_sent,
      statuses, latencies ? latency[latencies / 2] : -1.0, latencies ? latency[(int)(0.99 * (latencies - 1))] : -1.0,
      gate_heard_writer ? "true" : "false", stamps_checked, stamp_mismatches);
  dds_delete(participant);
  return (invalid == 0 && (huge_mode || received >= 0.9 * (count - bad_sent))) ? 0 : 1;
}
