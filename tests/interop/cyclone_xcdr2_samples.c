/* XCDR2 payloads serialized by Cyclone DDS, an implementation independent of
 * confgate's: one Detection and one vision_msgs Detection2DArray with known
 * values, written and taken back in one process (dds_takecdr), their bytes
 * saved as OUTDIR/detection.cdr and OUTDIR/detection2darray.cdr. Built twice:
 * with the final types and with the same types appendable (idlc -x appendable).
 * Usage: cyclone_xcdr2_samples DOMAIN OUTDIR */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "confgate_msgs/msg/Detection.h"
#include "dds/dds.h"
#include "dds/ddsi/ddsi_serdata.h"
#include "vision_msgs/msg/Detection2DArray.h"

static int save(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* name, const void* sample,
                const char* path) {
  const dds_entity_t topic = dds_create_topic(participant, desc, name, NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  const dds_data_representation_id_t xcdr2[1] = {DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(qos, 1, xcdr2);
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0 || writer < 0 || dds_write(writer, sample) < 0) return 1;
  struct ddsi_serdata* data = NULL;
  dds_sample_info_t info;
  for (int i = 0; i < 100 && dds_takecdr(reader, &data, 1, &info, DDS_ANY_STATE) != 1; ++i) dds_sleepfor(DDS_MSECS(10));
  if (data == NULL) return 1;
  const uint32_t size = ddsi_serdata_size(data);
  unsigned char* bytes = malloc(size);
  ddsi_serdata_to_ser(data, 0, size, bytes);
  FILE* f = fopen(path, "wb");
  if (f == NULL || fwrite(bytes, 1, size, f) != size) return 1;
  fclose(f);
  free(bytes);
  ddsi_serdata_unref(data);
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s DOMAIN OUTDIR\n", argv[0]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (participant < 0) return 2;
  char path[4096];

  confgate_msgs_msg_dds__Detection_ d;
  memset(&d, 0, sizeof d);
  d.header.stamp.sec = 1700000000;
  d.header.stamp.nanosec = 250000000;
  d.header.frame_id = "cam";
  d.stream_id = "uav7";
  d.sequence_number = 42;
  d.cx = 0.25;
  d.cy = 0.75;
  d.area = 0.0625;
  d.aspect_ratio = 1.5;
  d.score = 0.875;
  d.image_width = 640;
  d.image_height = 480;
  d.has_prediction = true;
  d.prediction = -12.5;
  d.ground_truth = 33.0;
  snprintf(path, sizeof path, "%s/detection.cdr", argv[2]);
  if (save(participant, &confgate_msgs_msg_dds__Detection__desc, "xcdr2_detection", &d, path)) return 1;

  vision_msgs_msg_dds__ObjectHypothesisWithPose_ hyp[2];
  memset(hyp, 0, sizeof hyp);
  hyp[0].hypothesis.class_id = "person";
  hyp[0].hypothesis.score = 0.5;
  hyp[0].pose.pose.orientation.w = 1.0;
  hyp[0].pose.covariance[35] = 9.0;
  hyp[1].hypothesis.class_id = "ugv";
  hyp[1].hypothesis.score = 0.75;
  hyp[1].pose.pose.position.z = -2.0;
  vision_msgs_msg_dds__Detection2D_ det[2];
  memset(det, 0, sizeof det);
  det[0].header.frame_id = "a";
  det[0].results._buffer = hyp;
  det[0].results._length = det[0].results._maximum = 2;
  det[0].bbox.center.position.x = 320.0;
  det[0].bbox.center.position.y = 240.0;
  det[0].bbox.center.theta = 0.125;
  det[0].bbox.size_x = 64.0;
  det[0].bbox.size_y = 32.0;
  det[0].id = "first";
  det[1].header.stamp.sec = 7;
  det[1].header.frame_id = "bb";
  det[1].bbox.size_x = 1.0;
  det[1].id = "";
  vision_msgs_msg_dds__Detection2DArray_ a;
  memset(&a, 0, sizeof a);
  a.header.stamp.sec = 1700000001;
  a.header.stamp.nanosec = 5;
  a.header.frame_id = "camera_optical";
  a.detections._buffer = det;
  a.detections._length = a.detections._maximum = 2;
  snprintf(path, sizeof path, "%s/detection2darray.cdr", argv[2]);
  if (save(participant, &vision_msgs_msg_dds__Detection2DArray__desc, "xcdr2_detection2darray", &a, path)) return 1;
  dds_delete(participant);
  return 0;
}
