/* An independent DDS peer built with Cyclone DDS from comutar's IDL (rewritten with ROS 2
 * names by ros2_idl.py). It either subscribes to robot poses and prints them, or publishes them.
 *   cyclone_peer sub <domain> <topic> <count> <timeout_s>
 *   cyclone_peer pub <domain> <topic> <count> <period_ms>
 * Exit status 0 when <count> samples were received (sub) or sent to a matched reader (pub). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "RobotPose.h"
#include "dds/dds.h"

static int subscribe(dds_entity_t participant, dds_entity_t topic, int count, double timeout_s) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cyclone_peer: dds_create_reader: %s\n", dds_strretcode(-reader));
    return 2;
  }
  int received = 0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (received < count && dds_time() < end) {
    void* samples[1] = {NULL};
    dds_sample_info_t infos[1];
    comutar_msg_dds__RobotPose_ buffer;
    memset(&buffer, 0, sizeof buffer);
    samples[0] = &buffer;
    dds_return_t n = dds_take(reader, samples, infos, 1, 1);
    if (n > 0 && infos[0].valid_data) {
      printf("received %s %.3f %.3f %.3f frame=%s\n", buffer.robot_id, buffer.x, buffer.y, buffer.theta,
             buffer.frame_id);
      fflush(stdout);
      ++received;
    }
    if (n > 0) comutar_msg_dds__RobotPose__free(&buffer, DDS_FREE_CONTENTS);
    if (n <= 0) dds_sleepfor(DDS_MSECS(5));
  }
  return received >= count ? 0 : 1;
}

static int publish(dds_entity_t participant, dds_entity_t topic, int count, int period_ms) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  /* What a comutar reactive reader requests: a deadline and a liveliness lease. */
  dds_qset_deadline(qos, DDS_MSECS(100));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0) {
    fprintf(stderr, "cyclone_peer: dds_create_writer: %s\n", dds_strretcode(-writer));
    return 2;
  }
  /* Wait for a reader before publishing. */
  dds_publication_matched_status_t matched = {0};
  const dds_time_t end = dds_time() + DDS_SECS(15);
  while (matched.current_count == 0 && dds_time() < end) {
    dds_get_publication_matched_status(writer, &matched);
    dds_sleepfor(DDS_MSECS(5));
  }
  if (matched.current_count == 0) {
    fprintf(stderr, "cyclone_peer: no reader matched\n");
    return 1;
  }
  for (int i = 0; i < count; ++i) {
    comutar_msg_dds__RobotPose_ p;
    memset(&p, 0, sizeof p);
    p.stamp.sec = i;
    p.frame_id = "map";
    p.robot_id = "cyclone";
    p.x = 1.0 + i;
    p.y = -2.0;
    p.theta = 0.5;
    p.covariance[0] = 0.25;
    dds_write(writer, &p);
    dds_sleepfor(DDS_MSECS(period_ms));
  }
  dds_sleepfor(DDS_MSECS(200));
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 6 || (strcmp(argv[1], "sub") != 0 && strcmp(argv[1], "pub") != 0)) {
    fprintf(stderr, "usage: %s sub|pub <domain> <topic> <count> <timeout_s|period_ms>\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[2]);
  dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone_peer: dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  dds_entity_t topic = dds_create_topic(participant, &comutar_msg_dds__RobotPose__desc, argv[3], NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone_peer: dds_create_topic: %s\n", dds_strretcode(-topic));
    return 2;
  }
  int rc = strcmp(argv[1], "sub") == 0 ? subscribe(participant, topic, atoi(argv[4]), atof(argv[5]))
                                       : publish(participant, topic, atoi(argv[4]), atoi(argv[5]));
  dds_delete(participant);
  return rc;
}
