/* Reads ros_discovery_info as a ROS 2 tool does (reliable, transient local)
 * with Cyclone DDS, and resolves every GID a node lists to a topic through
 * the DDS builtin publication/subscription topics. Prints one JSON line:
 * {"participant": HEX, "nodes": [{"namespace", "name", "readers": [topics],
 * "writers": [topics]}]}; unresolved GIDs print as "?".
 * Usage: cyclone_graph_reader DOMAIN NODE_NAME TIMEOUT_S */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "rmw_dds_common.h"

#define MAX_ENDPOINTS 256
static struct {
  unsigned char gid[16];
  char topic[256];
} known[MAX_ENDPOINTS];
static int known_count = 0;

static void learn(dds_entity_t builtin) {
  void* samples[32] = {NULL};
  dds_sample_info_t infos[32];
  const int n = dds_take(builtin, samples, infos, 32, 32);
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data || known_count == MAX_ENDPOINTS) continue;
    const dds_builtintopic_endpoint_t* e = samples[i];
    memcpy(known[known_count].gid, e->key.v, 16);
    snprintf(known[known_count].topic, sizeof known[known_count].topic, "%s", e->topic_name);
    ++known_count;
  }
  if (n > 0) dds_return_loan(builtin, samples, n);
}

static const char* topic_of(const unsigned char* gid) {
  for (int i = 0; i < known_count; ++i)
    if (memcmp(known[i].gid, gid, 16) == 0) return known[i].topic;
  return NULL;
}

static void print_gids(const char* key, const dds_sequence_rmw_dds_common_msg_dds__Gid_* seq) {
  printf("\"%s\": [", key);
  for (uint32_t k = 0; k < seq->_length; ++k) {
    const char* t = topic_of(seq->_buffer[k].data);
    printf("%s\"%s\"", k ? ", " : "", t ? t : "?");
  }
  printf("]");
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN NODE_NAME TIMEOUT_S\n", argv[0]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  const dds_entity_t topic = dds_create_topic(participant, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                                              "ros_discovery_info", NULL, NULL);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t reader = dds_create_reader(participant, topic, q, NULL);
  const dds_entity_t pubs = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  const dds_entity_t subs = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL);
  if (reader < 0 || pubs < 0 || subs < 0) return 2;
  const int rounds = atoi(argv[3]) * 20;
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_* found = NULL;
  void* samples[8] = {NULL};
  dds_sample_info_t infos[8];
  int settle = 0;
  for (int r = 0; r < rounds; ++r) {
    learn(pubs);
    learn(subs);
    if (found == NULL) {
      const int n = dds_take(reader, samples, infos, 8, 8);
      for (int i = 0; i < n && found == NULL; ++i) {
        rmw_dds_common_msg_dds__ParticipantEntitiesInfo_* m = samples[i];
        if (!infos[i].valid_data) continue;
        for (uint32_t k = 0; k < m->node_entities_info_seq._length; ++k)
          if (strcmp(m->node_entities_info_seq._buffer[k].node_name, argv[2]) == 0) {
            found = samples[i];
            samples[i] = NULL;
          }
      }
      (void)n;
    } else if (++settle > 20) { /* one more second for discovery of every endpoint */
      break;
    }
    dds_sleepfor(DDS_MSECS(50));
  }
  if (found == NULL) {
    printf("{\"nodes\": []}\n");
    return 1;
  }
  learn(pubs);
  learn(subs);
  printf("{\"participant\": \"");
  for (int i = 0; i < 16; ++i) printf("%02x", found->gid.data[i]);
  printf("\", \"nodes\": [");
  for (uint32_t k = 0; k < found->node_entities_info_seq._length; ++k) {
    const rmw_dds_common_msg_dds__NodeEntitiesInfo_* n = &found->node_entities_info_seq._buffer[k];
    printf("%s{\"namespace\": \"%s\", \"name\": \"%s\", ", k ? ", " : "", n->node_namespace, n->node_name);
    print_gids("readers", &n->reader_gid_seq);
    printf(", ");
    print_gids("writers", &n->writer_gid_seq);
    printf("}");
  }
  printf("]}\n");
  dds_delete(participant);
  return 0;
}
