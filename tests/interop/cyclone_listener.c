/* A ROS 2 subscriber played by Cyclone DDS: reads what a confgate camera
 * node publishes, with rclcpp's SensorDataQoS (best effort, volatile, keep
 * last 5) and the vendor's default data representation for its types
 * (built twice: final types, which accept XCDR1, and appendable types,
 * which take XCDR2 only).
 * Usage: cyclone_listener DOMAIN NAMESPACE SECONDS [vision]
 *   vision: vision_msgs/Detection2DArray on rt/<ns>/detections_2d
 *   otherwise confgate_msgs/Detection on rt/<ns>/detections.
 * Prints one JSON line: messages, boxes, the ones out of order or not
 * finite, and the stamps' first and last values (integer nanoseconds). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "confgate_msgs/msg/Detection.h"
#include "dds/dds.h"
#include "vision_msgs/msg/Detection2DArray.h"

static int64_t ns_of(const builtin_interfaces_msg_dds__Time_* t) {
  return (int64_t)t->sec * 1000000000LL + (int64_t)t->nanosec;
}

int main(int argc, char** argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: %s DOMAIN NAMESPACE SECONDS [vision]\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char* ns = argv[2];
  const double seconds = atof(argv[3]);
  const int vision = argc >= 5 && strcmp(argv[4], "vision") == 0;
  char topic_name[256];
  snprintf(topic_name, sizeof topic_name, vision ? "rt/%s/detections_2d" : "rt/%s/detections", ns);
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  const dds_entity_t topic = dds_create_topic(
      participant, vision ? &vision_msgs_msg_dds__Detection2DArray__desc : &confgate_msgs_msg_dds__Detection__desc,
      topic_name, NULL, NULL);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 5);
  const dds_entity_t reader = dds_create_reader(participant, topic, q, NULL);
  dds_delete_qos(q);
  if (topic < 0 || reader < 0) {
    fprintf(stderr, "cannot create the reader\n");
    return 2;
  }
  long messages = 0, boxes = 0, empty = 0, out_of_order = 0, not_finite = 0, wrong_class = 0;
  int64_t first_stamp = 0, last_stamp = 0;
  const dds_time_t end = dds_time() + (dds_time_t)(seconds * 1e9);
  void* samples[8] = {NULL};
  dds_sample_info_t infos[8];
  while (dds_time() < end) {
    const int n = dds_take(reader, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      int64_t stamp;
      if (vision) {
        const vision_msgs_msg_dds__Detection2DArray_* a = samples[i];
        stamp = ns_of(&a->header.stamp);
        if (a->detections._length == 0) ++empty;
        for (uint32_t k = 0; k < a->detections._length; ++k) {
          const vision_msgs_msg_dds__Detection2D_* d = &a->detections._buffer[k];
          ++boxes;
          if (!(isfinite(d->bbox.center.position.x) && isfinite(d->bbox.center.position.y) && d->bbox.size_x > 0 &&
                d->bbox.size_y > 0))
            ++not_finite;
          if (d->results._length != 1 || strcmp(d->results._buffer[0].hypothesis.class_id, "ugv") != 0) ++wrong_class;
        }
      } else {
        const confgate_msgs_msg_dds__Detection_* d = samples[i];
        stamp = ns_of(&d->header.stamp);
        ++boxes;
        if (!(isfinite(d->cx) && isfinite(d->cy) && d->area > 0 && d->aspect_ratio > 0)) ++not_finite;
      }
      if (messages == 0) first_stamp = stamp;
      if (messages > 0 && stamp <= last_stamp) ++out_of_order;
      last_stamp = stamp;
      ++messages;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (n <= 0) dds_sleepfor(DDS_MSECS(5));
  }
  printf(
      "{\"messages\": %ld, \"boxes\": %ld, \"empty\": %ld, \"out_of_order\": %ld, \"not_finite\": %ld, "
      "\"wrong_class\": %ld, \"first_stamp_ns\": %lld, \"last_stamp_ns\": %lld}\n",
      messages, boxes, empty, out_of_order, not_finite, wrong_class, (long long)first_stamp, (long long)last_stamp);
  dds_delete(participant);
  return messages > 0 ? 0 : 1;
}
