/* An independent DDS peer built with Cyclone DDS from comutar's IDL (rewritten with ROS 2
 * names by ros2_idl.py). It subscribes to robot poses and prints them, publishes them, submits
 * a task to a comutar dispatcher, or reads the task table as a late joiner.
 *   cyclone_peer sub <domain> <topic> <count> <timeout_s>
 *   cyclone_peer pub <domain> <topic> <count> <period_ms>
 *   cyclone_peer submit <domain> <kind> <params_json> <timeout_s>   prints "accepted <id>" or "refused <why>"
 *   cyclone_peer table <domain> <count> <timeout_s>                 prints "task <id> <kind> <state>" per task
 *   cyclone_peer clock <domain> <count> <timeout_s>                 reads rt/clock as rclcpp does, prints "clock <s>"
 *   cyclone_peer tick <domain> <seconds> <count>                    publishes rt/clock as a ROS 2 simulator does
 *   cyclone_peer presence <domain> <robot> <timeout_s>              reads rt/comutar/robots as a late joiner, prints
 *                                                                   "robot <id> <version> actions <a> <b> ..." per robot
 *   cyclone_peer queries <domain> <count> <bytes>                  once a reader matches, publishes <count> malformed
 *                                                                   queries of <bytes> bytes on rt/comutar/queries
 *   cyclone_peer oversize <domain> <count> <members>                once readers match, publishes <count> announcements
 *                                                                   whose `excluded` has <members> names, as many
 *                                                                   demands with <members> refusals and as many queries
 *                                                                   of <members> bytes: past every wire limit
 *   cyclone_peer auction <domain> <timeout_s>                       reads rt/comutar/auction/announce and .../award,
 *                                                                   prints "announce <round> <task> <kind>" and
 *                                                                   "award <round> <task> <bidder>/<instance> <cost>"
 * Exit status 0 when <count> samples were received (sub, table), sent to a matched reader (pub),
 * the dispatcher replied (submit, accepted or not), <robot> was heard (presence), or an award
 * came (auction). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "comutar/msg/Auction.h"
#include "comutar/msg/Dispatch.h"
#include "comutar/msg/Framework.h"
#include "comutar/msg/RobotPose.h"
#include "rosgraph_msgs/msg/Clock.h"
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

static dds_qos_t* reliable(int transient_local) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  if (transient_local) {
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  }
  return qos;
}

/* A SUBMIT on rt/comutar/tasks/request, sent again every half second until the reply with its
 * request id comes on rt/comutar/tasks/reply: what any DDS program does to hand a task over. */
static int submit(dds_entity_t participant, const char* kind, const char* params, double timeout_s) {
  dds_entity_t req_topic =
      dds_create_topic(participant, &comutar_msg_dds__TaskRequest__desc, "rt/comutar/tasks/request", NULL, NULL);
  dds_entity_t rep_topic =
      dds_create_topic(participant, &comutar_msg_dds__TaskReply__desc, "rt/comutar/tasks/reply", NULL, NULL);
  dds_qos_t* qos = reliable(0);
  dds_entity_t writer = dds_create_writer(participant, req_topic, qos, NULL);
  dds_entity_t reader = dds_create_reader(participant, rep_topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0 || reader < 0) return 2;
  comutar_msg_dds__TaskRequest_ request;
  memset(&request, 0, sizeof request);
  char requester[32], request_id[48];
  snprintf(requester, sizeof requester, "cyclone-%d", (int)getpid());
  snprintf(request_id, sizeof request_id, "%s/1", requester);  /* unique per requester: a request sent again is this id */
  request.request_id = request_id;
  request.requester = requester;
  request.op = comutar_msg_dds__SUBMIT;
  request.task_id = "";
  request.task_kind = (char*)kind;
  request.params_json = (char*)params;
  request.at = 0.0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  dds_time_t resend = 0;
  while (dds_time() < end) {
    if (dds_time() >= resend) {
      dds_write(writer, &request);
      resend = dds_time() + DDS_MSECS(500);
    }
    void* samples[1] = {NULL};
    dds_sample_info_t infos[1];
    comutar_msg_dds__TaskReply_ reply;
    memset(&reply, 0, sizeof reply);
    samples[0] = &reply;
    dds_return_t n = dds_take(reader, samples, infos, 1, 1);
    if (n > 0 && infos[0].valid_data && strcmp(reply.request_id, request.request_id) == 0) {
      if (reply.accepted) {
        printf("accepted %s by %s\n", reply.task_id, reply.dispatcher);
      } else {
        printf("refused %s\n", reply.error);
      }
      comutar_msg_dds__TaskReply__free(&reply, DDS_FREE_CONTENTS);
      return 0;
    }
    if (n > 0) comutar_msg_dds__TaskReply__free(&reply, DDS_FREE_CONTENTS);
    dds_sleepfor(DDS_MSECS(5));
  }
  fprintf(stderr, "cyclone_peer: no dispatcher replied\n");
  return 1;
}

/* The task table as a late joiner reads it: TRANSIENT_LOCAL, one instance per task. */
static int table(dds_entity_t participant, int count, double timeout_s) {
  dds_entity_t topic = dds_create_topic(participant, &comutar_msg_dds__TaskStatus__desc, "rt/comutar/tasks", NULL, NULL);
  dds_qos_t* qos = reliable(1);
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) return 2;
  static const char* states[] = {"pending", "announced", "running", "completed", "failed", "cancelled"};
  int seen = 0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (seen < count && dds_time() < end) {
    void* samples[1] = {NULL};
    dds_sample_info_t infos[1];
    comutar_msg_dds__TaskStatus_ status;
    memset(&status, 0, sizeof status);
    samples[0] = &status;
    dds_return_t n = dds_take(reader, samples, infos, 1, 1);
    if (n > 0 && infos[0].valid_data) {
      const unsigned s = (unsigned)status.state;
      printf("task %s %s %s\n", status.task_id, status.task_kind, s < 6 ? states[s] : "?");
      fflush(stdout);
      ++seen;
    }
    if (n > 0) comutar_msg_dds__TaskStatus__free(&status, DDS_FREE_CONTENTS);
    if (n <= 0) dds_sleepfor(DDS_MSECS(5));
  }
  return seen >= count ? 0 : 1;
}

/* rt/clock as rclcpp's TimeSource reads it (ClockQoS: BEST_EFFORT, KEEP_LAST 1). */
static int clock_sub(dds_entity_t participant, int count, double timeout_s) {
  dds_entity_t topic = dds_create_topic(participant, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) return 2;
  int seen = 0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (seen < count && dds_time() < end) {
    void* samples[1] = {NULL};
    dds_sample_info_t infos[1];
    rosgraph_msgs_msg_dds__Clock_ c;
    memset(&c, 0, sizeof c);
    samples[0] = &c;
    dds_return_t n = dds_take(reader, samples, infos, 1, 1);
    if (n > 0 && infos[0].valid_data) {
      printf("clock %d.%09u\n", (int)c.clock.sec, (unsigned)c.clock.nanosec);
      fflush(stdout);
      ++seen;
    }
    if (n <= 0) dds_sleepfor(DDS_MSECS(5));
  }
  return seen >= count ? 0 : 1;
}

/* rt/clock as a ROS 2 simulator publishes it (RELIABLE, KEEP_LAST 1), every 20 ms, the time
 * going up by 0.1 s from <seconds> on. */
static int clock_pub(dds_entity_t participant, double seconds, int count) {
  dds_entity_t topic = dds_create_topic(participant, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0) return 2;
  for (int i = 0; i < count; ++i) {
    const double t = seconds + 0.1 * i;
    rosgraph_msgs_msg_dds__Clock_ c;
    c.clock.sec = (int32_t)t;
    c.clock.nanosec = (uint32_t)((t - (double)(int32_t)t) * 1e9 + 0.5);
    if (dds_write(writer, &c) < 0) return 2;
    dds_sleepfor(DDS_MSECS(20));
  }
  return 0;
}

/* Presence as any DDS tool reads it: RELIABLE, TRANSIENT_LOCAL, one sample per robot. */
static int presence(dds_entity_t participant, const char* robot, double timeout_s) {
  dds_entity_t topic =
      dds_create_topic(participant, &comutar_msg_dds__RobotAnnouncement__desc, "rt/comutar/robots", NULL, NULL);
  dds_qos_t* qos = reliable(1);
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) return 2;
  int found = 0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (!found && dds_time() < end) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    if (dds_take(reader, samples, &info, 1, 1) > 0) {
      const comutar_msg_dds__RobotAnnouncement_* a = samples[0];
      if (info.valid_data) {
        printf("robot %s %s actions", a->robot_id, a->comutar_version);
        for (uint32_t i = 0; i < a->actions._length; ++i) printf(" %s", a->actions._buffer[i].instance);
        printf("\n");
        fflush(stdout);
        found = strcmp(a->robot_id, robot) == 0;
      }
      dds_return_loan(reader, samples, 1);
    } else {
      dds_sleepfor(DDS_MSECS(10));
    }
  }
  return found ? 0 : 1;
}

/* The auction's public topics, as an observer reads them (RELIABLE, VOLATILE). */
static int auction(dds_entity_t participant, double timeout_s) {
  dds_entity_t at = dds_create_topic(participant, &comutar_msg_dds__Announcement__desc, "rt/comutar/auction/announce",
                                     NULL, NULL);
  dds_entity_t wt = dds_create_topic(participant, &comutar_msg_dds__Award__desc, "rt/comutar/auction/award", NULL, NULL);
  dds_qos_t* qos = reliable(0);
  dds_entity_t announces = dds_create_reader(participant, at, qos, NULL);
  dds_entity_t awards = dds_create_reader(participant, wt, qos, NULL);
  dds_delete_qos(qos);
  if (announces < 0 || awards < 0) return 2;
  int awarded = 0;
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (!awarded && dds_time() < end) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    int any = 0;
    if (dds_take(announces, samples, &info, 1, 1) > 0) {
      const comutar_msg_dds__Announcement_* a = samples[0];
      for (uint32_t i = 0; info.valid_data && i < a->tasks._length; ++i) {
        printf("announce %s %s %s\n", a->auction_id, a->tasks._buffer[i].task_id, a->tasks._buffer[i].task_kind);
      }
      dds_return_loan(announces, samples, 1);
      any = 1;
    }
    samples[0] = NULL;
    if (dds_take(awards, samples, &info, 1, 1) > 0) {
      const comutar_msg_dds__Award_* w = samples[0];
      for (uint32_t i = 0; info.valid_data && i < w->awards._length; ++i) {
        const comutar_msg_dds__TaskAward_* x = &w->awards._buffer[i];
        printf("award %s %s %s/%s %.2f\n", w->auction_id, x->task_id, x->bidder, x->instance, x->cost);
        awarded = 1;
      }
      dds_return_loan(awards, samples, 1);
      any = 1;
    }
    fflush(stdout);
    if (!any) dds_sleepfor(DDS_MSECS(5));
  }
  return awarded ? 0 : 1;
}

/* A flood of malformed queries, as a hostile peer sends them (what each robot must not log whole). */
static int queries(dds_entity_t participant, int count, int bytes) {
  dds_entity_t topic = dds_create_topic(participant, &comutar_msg_dds__QueryRequest__desc, "rt/comutar/queries", NULL, NULL);
  dds_qos_t* qos = reliable(0);
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));  /* 2 MB samples take a while */
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0) return 2;
  dds_publication_matched_status_t matched = {0};
  const dds_time_t end = dds_time() + DDS_SECS(15);
  while (matched.current_count == 0 && dds_time() < end) {
    dds_get_publication_matched_status(writer, &matched);
    dds_sleepfor(DDS_MSECS(10));
  }
  if (matched.current_count == 0) return 1;
  char* junk = malloc((size_t)bytes + 1);
  if (junk == NULL) return 2;
  memset(junk, 'x', (size_t)bytes);
  junk[bytes] = '\0';
  char id[32];
  for (int i = 0; i < count; ++i) {
    comutar_msg_dds__QueryRequest_ q;
    memset(&q, 0, sizeof q);
    snprintf(id, sizeof id, "flood/%d", i);
    q.query_id = id;
    q.consumer = junk;
    q.query = junk;
    q.deadline = 1.0;
    const dds_return_t rc = dds_write(writer, &q);
    if (rc < 0) {
      fprintf(stderr, "cyclone_peer: query %d: %s\n", i, dds_strretcode(-rc));
      return 2;
    }
    dds_sleepfor(DDS_MSECS(50));  /* every one delivered: a reader keeps only its last few */
  }
  dds_sleepfor(DDS_MSECS(500));
  free(junk);
  printf("sent %d queries of %d bytes\n", count, bytes);
  return 0;
}

/* A writer on `name` that waits up to 15 s for a reader; KEEP_LAST 1, so what a reader refuses (and
 * never acknowledges) does not pile up and block the next write. */
static dds_entity_t oversize_writer(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* name) {
  dds_entity_t topic = dds_create_topic(participant, desc, name, NULL, NULL);
  dds_qos_t* qos = reliable(0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  dds_publication_matched_status_t matched = {0};
  const dds_time_t end = dds_time() + DDS_SECS(15);
  while (writer >= 0 && matched.current_count == 0 && dds_time() < end) {
    dds_get_publication_matched_status(writer, &matched);
    dds_sleepfor(DDS_MSECS(10));
  }
  return matched.current_count == 0 ? -1 : writer;
}

/* Issue #17's "10^6-member sequences": samples of megabytes, each a few bytes per member. A write
 * that times out (the reader refused the last one) is counted, not an error. */
static int oversize(dds_entity_t participant, int count, int members) {
  dds_entity_t announce = oversize_writer(participant, &comutar_msg_dds__Announcement__desc, "rt/comutar/auction/announce");
  dds_entity_t demands = oversize_writer(participant, &comutar_msg_dds__DemandMessage__desc, "rt/comutar/demands");
  dds_entity_t queries = oversize_writer(participant, &comutar_msg_dds__QueryRequest__desc, "rt/comutar/queries");
  if (announce < 0 || demands < 0 || queries < 0) {
    fprintf(stderr, "cyclone_peer: no reader matched\n");
    return 1;
  }
  char** names = malloc(sizeof(char*) * (size_t)members);
  char* junk = malloc((size_t)members + 1);
  if (names == NULL || junk == NULL) return 2;
  for (int i = 0; i < members; ++i) names[i] = "x";
  memset(junk, 'x', (size_t)members);
  junk[members] = '\0';
  int sent = 0, timed_out = 0;
  for (int i = 0; i < count; ++i) {
    comutar_msg_dds__Announcement_ a;
    memset(&a, 0, sizeof a);
    a.auction_id = "big/1";
    a.auctioneer = "big";
    a.deadline = 1.0;
    a.excluded._length = a.excluded._maximum = (uint32_t)members;
    a.excluded._buffer = names;
    comutar_msg_dds__DemandMessage_ d;
    memset(&d, 0, sizeof d);
    d.request_id = "big/1";
    d.sender = d.owner = d.holder = d.reason = "big";
    d.refusals._length = d.refusals._maximum = (uint32_t)members;
    d.refusals._buffer = names;
    comutar_msg_dds__QueryRequest_ q;
    memset(&q, 0, sizeof q);
    q.query_id = "big/1";
    q.consumer = "big";
    q.query = junk;
    const dds_return_t rc[3] = {dds_write(announce, &a), dds_write(demands, &d), dds_write(queries, &q)};
    for (int k = 0; k < 3; ++k) {
      if (rc[k] == DDS_RETCODE_OK) ++sent;
      else if (rc[k] == DDS_RETCODE_TIMEOUT) ++timed_out;
      else {
        fprintf(stderr, "cyclone_peer: write %d: %s\n", i, dds_strretcode(-rc[k]));
        return 2;
      }
    }
    dds_sleepfor(DDS_MSECS(200));
  }
  dds_sleepfor(DDS_MSECS(1000));
  free(names);
  free(junk);
  printf("sent %d samples of %d members (%d writes timed out)\n", sent, members, timed_out);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 5 && (strcmp(argv[1], "clock") == 0 || strcmp(argv[1], "tick") == 0)) {
    dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
    if (p < 0) return 2;
    const int rc = strcmp(argv[1], "clock") == 0 ? clock_sub(p, atoi(argv[3]), atof(argv[4]))
                                                 : clock_pub(p, atof(argv[3]), atoi(argv[4]));
    dds_delete(p);
    return rc;
  }
  if ((argc == 5 && strcmp(argv[1], "presence") == 0) || (argc == 4 && strcmp(argv[1], "auction") == 0)) {
    dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
    if (p < 0) return 2;
    const int rc = argc == 5 ? presence(p, argv[3], atof(argv[4])) : auction(p, atof(argv[3]));
    dds_delete(p);
    return rc;
  }
  if (argc == 5 && strcmp(argv[1], "oversize") == 0) {
    dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
    if (p < 0) return 2;
    const int rc = oversize(p, atoi(argv[3]), atoi(argv[4]));
    dds_delete(p);
    return rc;
  }
  if (argc == 5 && strcmp(argv[1], "queries") == 0) {
    dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
    if (p < 0) return 2;
    const int rc = queries(p, atoi(argv[3]), atoi(argv[4]));
    dds_delete(p);
    return rc;
  }
  const int tasks = argc >= 2 && (strcmp(argv[1], "submit") == 0 || strcmp(argv[1], "table") == 0);
  if ((tasks && argc != (strcmp(argv[1], "submit") == 0 ? 6 : 5)) ||
      (!tasks && (argc != 6 || (strcmp(argv[1], "sub") != 0 && strcmp(argv[1], "pub") != 0)))) {
    fprintf(stderr, "usage: %s sub|pub <domain> <topic> <count> <timeout_s|period_ms>\n"
                    "       %s submit <domain> <kind> <params_json> <timeout_s>\n"
                    "       %s table <domain> <count> <timeout_s>\n", argv[0], argv[0], argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[2]);
  dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone_peer: dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  if (tasks) {
    const int rc = strcmp(argv[1], "submit") == 0 ? submit(participant, argv[3], argv[4], atof(argv[5]))
                                                  : table(participant, atoi(argv[3]), atof(argv[4]));
    dds_delete(participant);
    return rc;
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
