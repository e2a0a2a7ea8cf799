/* A load generator of `confgate-bench fleet --load cyclone`: the same
 * protocol as the Fast DDS one (fleet_bench.cpp, run_load) from an
 * independent DDS, Cyclone DDS, with rclcpp's stock QoS: detections
 * best effort, keep last 5 (SensorDataQoS), commands read reliable,
 * keep last 10 (the default QoS), nothing requested beyond that.
 *
 * Why a second generator: on this machine the Fast DDS 2.9 generators cost
 * more CPU per detection than the gates they load (Debian builds it
 * without NDEBUG, so every reliable reader's WriterProxy call asserts its
 * lock owner with a gettid() system call, and each UDP send sets
 * SO_SNDTIMEO first). The fleet's vehicles and cameras are other machines;
 * the cheaper the load on this one, the closer the bench measures the gates.
 *
 * Usage: confgate-bench-cyclone-load DOMAIN PAIRS INDEX COUNT RATE SECONDS DIR OFFER_DEADLINES
 *   it serves pairs INDEX, INDEX + COUNT, ... of pair0 .. pair<PAIRS-1>;
 *   DIR/ready_INDEX when matched, then waits for DIR/go (a wall-clock start
 *   time), sends for SECONDS, waits 2 s for the last commands, writes
 *   DIR/load_INDEX.json and DIR/rtt_INDEX.bin (float ms, as the Fast DDS one). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "confgate_msgs/msg/Detection.h"
#include "confgate_msgs/msg/HeadingCommand.h"
#include "dds/dds.h"
#include "load_detection.h"

enum { kRing = 256, kTake = 16 };

typedef struct {
  char ns[32], frame_id[48];
  dds_entity_t writer, reader;
  confgate_msgs_msg_dds__Detection_ detection;
  int64_t sent_at_ns[kRing]; /* by sequence number modulo the ring; 0: free */
  uint64_t answered, late;
  float* rtt_ms;
  size_t rtt_count, rtt_capacity;
} Pair;

static int64_t steady_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void sleep_until_wall(double t) {
  const double dt = t - wall_now();
  if (dt <= 0) return;
  struct timespec ts = {(time_t)dt, (long)((dt - floor(dt)) * 1e9)};
  nanosleep(&ts, NULL);
}

static double own_cpu_seconds(void) {
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  return (double)u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + (double)u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
}

/* Runs on Cyclone's receive thread: takes the pair's commands and times
 * each against its detection's send time. */
static void on_commands(dds_entity_t reader, void* arg) {
  Pair* p = arg;
  void* samples[kTake] = {NULL};
  dds_sample_info_t infos[kTake];
  const int64_t now = steady_ns();
  int n;
  while ((n = dds_take(reader, samples, infos, kTake, kTake)) > 0) {
    for (int k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const confgate_msgs_msg_dds__HeadingCommand_* c = samples[k];
      /* Stale, timed-out and rejected HOLDs answer no new detection. */
      if (c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_STALE ||
          c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_PLUGIN_TIMEOUT ||
          c->reason == confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_REJECTED_INPUT)
        continue;
      const int64_t sent = __atomic_exchange_n(&p->sent_at_ns[c->sequence_number % kRing], 0, __ATOMIC_ACQ_REL);
      if (sent == 0) {
        /* A stream that stopped is escalated to SAFE under its last sequence number: no answer. */
        if (c->reason != confgate_msgs_msg_dds__HeadingCommand_Constants_REASON_ESCALATED)
          ++p->late; /* its slot was reused (answered 256 periods later) or it came twice */
        continue;
      }
      ++p->answered;
      if (p->rtt_count < p->rtt_capacity) p->rtt_ms[p->rtt_count++] = (float)((double)(now - sent) * 1e-6);
    }
    dds_return_loan(reader, samples, n);
  }
}

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "confgate-bench-cyclone-load: %s: %s\n", what, dds_strretcode(rc < 0 ? -rc : rc));
  return 2;
}

int main(int argc, char** argv) {
  if (argc != 9) {
    fprintf(stderr, "usage: %s DOMAIN PAIRS INDEX COUNT RATE SECONDS DIR OFFER_DEADLINES\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const int pairs_total = atoi(argv[2]), index = atoi(argv[3]), count = atoi(argv[4]);
  const double rate = atof(argv[5]), seconds = atof(argv[6]);
  const char* dir = argv[7];
  const int offer_deadlines = strcmp(argv[8], "true") == 0 || strcmp(argv[8], "1") == 0;
  if (pairs_total < 1 || count < 1 || index < 0 || index >= count || !(rate > 0) || !(seconds > 0)) {
    fprintf(stderr, "confgate-bench-cyclone-load: bad arguments\n");
    return 2;
  }
  /* Loopback only, as the gates (interfaces: [127.0.0.1]); discovery by multicast on it. */
  const dds_entity_t dom =
      dds_create_domain(domain,
                        "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\" "
                        "multicast=\"true\"/></Interfaces></General></Domain></CycloneDDS>");
  if (dom < 0) return fail("dds_create_domain", dom);
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return fail("dds_create_participant", participant);

  dds_qos_t* wq = dds_create_qos(); /* rclcpp::SensorDataQoS() */
  dds_qset_reliability(wq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(wq, DDS_DURABILITY_VOLATILE);
  dds_qset_history(wq, DDS_HISTORY_KEEP_LAST, 5);
  if (offer_deadlines) { /* what the Fast DDS generator offers with --offer-deadlines true */
    dds_qset_deadline(wq, DDS_MSECS(500));
    dds_qset_liveliness(wq, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  }
  dds_qos_t* rq = dds_create_qos(); /* rclcpp's default QoS */
  dds_qset_reliability(rq, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(rq, DDS_DURABILITY_VOLATILE);
  dds_qset_history(rq, DDS_HISTORY_KEEP_LAST, 10);

  const size_t n = (size_t)((pairs_total - index + count - 1) / count);
  const size_t expected = (size_t)(rate * seconds) + 16;
  Pair* pairs = calloc(n, sizeof(Pair));
  if (!pairs) return 2;
  for (size_t k = 0; k < n; ++k) {
    Pair* p = &pairs[k];
    const int i = index + (int)k * count;
    snprintf(p->ns, sizeof p->ns, "pair%d", i);
    snprintf(p->frame_id, sizeof p->frame_id, "pair%d/camera", i);
    char topic[96];
    snprintf(topic, sizeof topic, "rt/%s/detections", p->ns);
    const dds_entity_t det_topic =
        dds_create_topic(participant, &confgate_msgs_msg_dds__Detection__desc, topic, NULL, NULL);
    snprintf(topic, sizeof topic, "rt/%s/heading_command", p->ns);
    const dds_entity_t cmd_topic =
        dds_create_topic(participant, &confgate_msgs_msg_dds__HeadingCommand__desc, topic, NULL, NULL);
    if (det_topic < 0 || cmd_topic < 0) return fail("dds_create_topic", det_topic < 0 ? det_topic : cmd_topic);
    p->rtt_capacity = expected;
    p->rtt_ms = malloc(expected * sizeof(float));
    if (!p->rtt_ms) return 2;
    p->writer = dds_create_writer(participant, det_topic, wq, NULL);
    dds_listener_t* listener = dds_create_listener(p);
    dds_lset_data_available(listener, on_commands);
    p->reader = dds_create_reader(participant, cmd_topic, rq, listener);
    dds_delete_listener(listener);
    if (p->writer < 0 || p->reader < 0) return fail("create writer/reader", p->writer < 0 ? p->writer : p->reader);
    p->detection.stream_id = p->ns;
    p->detection.header.frame_id = p->frame_id;
    p->detection.cy = kLoadCy;
    p->detection.area = kLoadArea;
    p->detection.aspect_ratio = kLoadAspectRatio;
    p->detection.score = kLoadScore;
    p->detection.image_width = kLoadImageSide;
    p->detection.image_height = kLoadImageSide;
    p->detection.has_prediction = true;
  }
  dds_delete_qos(wq);
  dds_delete_qos(rq);

  /* Matched both ways (up to 180 s), then 0.5 s for the gates to see our writers too. */
  int all_matched = 0;
  for (int attempt = 0; attempt < 3600 && !all_matched; ++attempt) {
    all_matched = 1;
    for (size_t k = 0; k < n && all_matched; ++k) {
      dds_publication_matched_status_t pub;
      dds_subscription_matched_status_t sub;
      dds_get_publication_matched_status(pairs[k].writer, &pub);
      dds_get_subscription_matched_status(pairs[k].reader, &sub);
      all_matched = pub.current_count > 0 && sub.current_count > 0;
    }
    if (!all_matched) dds_sleepfor(DDS_MSECS(50));
  }
  dds_sleepfor(DDS_MSECS(500));
  char path[4096];
  snprintf(path, sizeof path, "%s/ready_%d", dir, index);
  FILE* f = fopen(path, "w");
  if (!f) return 2;
  fputs(all_matched ? "matched\n" : "timeout\n", f);
  fclose(f);

  double start = 0;
  snprintf(path, sizeof path, "%s/go", dir);
  while (start == 0) {
    f = fopen(path, "r");
    if (f) {
      if (fscanf(f, "%lf", &start) != 1) start = 0;
      fclose(f);
    }
    if (start == 0) dds_sleepfor(DDS_MSECS(10));
  }
  sleep_until_wall(start);
  const double cpu_at_start = own_cpu_seconds();
  const int64_t t0 = steady_ns();
  const double period_ns = 1e9 / rate;
  const uint64_t frames = (uint64_t)llround(rate * seconds);
  uint64_t sent = 0;
  for (uint64_t frame = 1; frame <= frames; ++frame) {
    for (size_t k = 0; k < n; ++k) {
      /* Pair k of n sends at phase k / n of each period, as independent cameras would. */
      const int64_t due = t0 + (int64_t)(((double)(frame - 1) + (double)k / (double)n) * period_ns);
      if (due > steady_ns() + 200000) {
        const struct timespec ts = {(time_t)(due / 1000000000), (long)(due % 1000000000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
      }
      Pair* p = &pairs[k];
      confgate_msgs_msg_dds__Detection_* d = &p->detection;
      const double now = wall_now(); /* capture time: the gate checks its age */
      d->header.stamp.sec = (int32_t)floor(now);
      d->header.stamp.nanosec = (uint32_t)((now - floor(now)) * 1e9);
      d->sequence_number = frame;
      d->cx = load_cx(frame);
      d->prediction = load_prediction(frame);
      d->ground_truth = d->prediction;
      __atomic_store_n(&p->sent_at_ns[frame % kRing], steady_ns(), __ATOMIC_RELEASE);
      dds_write(p->writer, d);
      ++sent;
    }
  }
  const double load_cpu = own_cpu_seconds() - cpu_at_start;
  dds_sleepfor(DDS_SECS(2)); /* the last commands come back */
  /* Readers off first: no callback touches the counts while they are summed. */
  for (size_t k = 0; k < n; ++k) dds_set_listener(pairs[k].reader, NULL);
  uint64_t answered = 0, late = 0;
  snprintf(path, sizeof path, "%s/rtt_%d.bin", dir, index);
  FILE* rtt = fopen(path, "wb");
  if (!rtt) return 2;
  for (size_t k = 0; k < n; ++k) {
    answered += pairs[k].answered;
    late += pairs[k].late;
    fwrite(pairs[k].rtt_ms, sizeof(float), pairs[k].rtt_count, rtt);
  }
  fclose(rtt);
  const double elapsed = (double)(steady_ns() - t0) * 1e-9;
  snprintf(path, sizeof path, "%s/load_%d.json", dir, index);
  f = fopen(path, "w");
  if (!f) return 2;
  fprintf(f,
          "{\"pairs\": %zu, \"matched\": %s, \"sent\": %llu, \"answered\": %llu, \"late\": %llu, \"seconds\": %.3f, "
          "\"cpu_seconds\": %.4f, \"dds\": \"cyclone\"}\n",
          n, all_matched ? "true" : "false", (unsigned long long)sent, (unsigned long long)answered,
          (unsigned long long)late, elapsed, load_cpu);
  fclose(f);
  dds_delete(participant);
  dds_delete(dom);
  for (size_t k = 0; k < n; ++k) free(pairs[k].rtt_ms);
  free(pairs);
  return 0;
}
