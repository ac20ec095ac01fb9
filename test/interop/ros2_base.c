/* A ROS 2 robot base as seen on the wire, written with Cyclone DDS from the IDL comutar installs
 * (share/comutar/idl, unchanged): what a real base's driver does, with none of comutar's code.
 *
 *   ros2_base base <domain> <ns> <seconds> [odom_stops_at]
 *     Publishes nav_msgs/Odometry on rt/<ns>/odom at 20 Hz (SensorDataQoS), sensor_msgs/LaserScan
 *     on rt/<ns>/scan at 10 Hz (181 beams over 180 degrees, the walls of a 12 m x 12 m room
 *     centred on the start), obeys geometry_msgs/Twist on rt/<ns>/cmd_vel (default QoS; a command
 *     older than 0.5 s stops it, as base drivers do) and integrates its pose at 100 Hz from
 *     (0, 0, 0), stamped with the system's clock (ROS time). With odom_stops_at, odometry stops
 *     that many seconds after the first non-zero Twist, for 3 s, while the rest goes on.
 *     Prints "twists <n> nonzero <m>", "blind_nonzero <k>" (non-zero Twists received from 0.6 s
 *     after odometry stopped until it resumed) and "final <x> <y> <yaw>". Exit 0 when a non-zero Twist came.
 *
 *   ros2_base listen <domain> <robot> <timeout_s>
 *     Reads what `comutar sim-server` publishes for <robot> as any ROS 2 node would (rt/<robot>/odom,
 *     rt/<robot>/scan, rt/clock, rt/map), drives it forward on rt/<robot>/cmd_vel at 0.2 m/s, and
 *     prints one line per topic and "moved <dx>" (how far odometry went). Exit 0 when every topic
 *     was decoded and the body moved.
 *
 *   ros2_base nodes <domain> <name> <timeout_s> [humble]
 *     Reads ros_discovery_info as ROS 2's graph cache does (rmw_dds_common/ParticipantEntitiesInfo,
 *     transient local; Iron-on layout, or Humble's 24-byte Gids) and prints "node <namespace>
 *     <name> readers <r> writers <w>" for each node heard. Exit 0 once node <name> was heard with
 *     readers and writers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "humble/ParticipantEntitiesInfoHumble.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/LaserScan.h"

#define BEAMS 181

static double now_s(void) { return (double)dds_time() * 1e-9; }

static void stamp(builtin_interfaces_msg_dds__Time_* t, double s) {
  t->sec = (int32_t)floor(s);
  t->nanosec = (uint32_t)((s - floor(s)) * 1e9);
}

static dds_qos_t* sensor_qos(void) { /* rclcpp::SensorDataQoS */
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 5);
  return q;
}

static dds_qos_t* default_qos(void) { /* rclcpp's default */
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  return q;
}

static dds_entity_t endpoint(dds_entity_t p, const dds_topic_descriptor_t* desc, const char* ns, const char* name,
                             int writer, dds_qos_t* qos) {
  char topic_name[256];
  if (ns[0] == '\0') {
    snprintf(topic_name, sizeof topic_name, "rt/%s", name);
  } else {
    snprintf(topic_name, sizeof topic_name, "rt/%s/%s", ns, name);
  }
  dds_entity_t t = dds_create_topic(p, desc, topic_name, NULL, NULL);
  dds_entity_t e = writer ? dds_create_writer(p, t, qos, NULL) : dds_create_reader(p, t, qos, NULL);
  dds_delete_qos(qos);
  if (e < 0) fprintf(stderr, "ros2_base: %s: %s\n", topic_name, dds_strretcode(-e));
  return e;
}

/* Range from (x, y) along `a` to the walls at |x| = 6, |y| = 6. */
static float wall_range(double x, double y, double a) {
  double best = 1e9;
  const double c = cos(a), s = sin(a);
  if (c > 1e-9) best = fmin(best, (6.0 - x) / c);
  if (c < -1e-9) best = fmin(best, (-6.0 - x) / c);
  if (s > 1e-9) best = fmin(best, (6.0 - y) / s);
  if (s < -1e-9) best = fmin(best, (-6.0 - y) / s);
  return best > 10.0 ? INFINITY : (float)best;
}

static int base(dds_entity_t p, const char* ns, double seconds, double odom_stops_at) {
  dds_entity_t odom_w = endpoint(p, &nav_msgs_msg_dds__Odometry__desc, ns, "odom", 1, sensor_qos());
  dds_entity_t scan_w = endpoint(p, &sensor_msgs_msg_dds__LaserScan__desc, ns, "scan", 1, sensor_qos());
  dds_entity_t cmd_r = endpoint(p, &geometry_msgs_msg_dds__Twist__desc, ns, "cmd_vel", 0, default_qos());
  if (odom_w < 0 || scan_w < 0 || cmd_r < 0) return 2;
  double x = 0, y = 0, yaw = 0, v = 0, w = 0, cmd_at = -1e9, first_twist = -1;
  int twists = 0, nonzero = 0, blind_nonzero = 0;
  float ranges[BEAMS];
  const double start = now_s();
  double last = start, next_odom = start, next_scan = start;
  while (now_s() - start < seconds) {
    const double t = now_s();
    geometry_msgs_msg_dds__Twist_ cmd;
    void* samples[1] = {&cmd};
    dds_sample_info_t info;
    while (dds_take(cmd_r, samples, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      ++twists;
      v = cmd.linear.x;
      w = cmd.angular.z;
      cmd_at = t;
      if (v != 0.0 || w != 0.0) {
        if (first_twist < 0) first_twist = t;
        ++nonzero;
        if (odom_stops_at > 0 && t > first_twist + odom_stops_at + 0.6 && t < first_twist + odom_stops_at + 3.0) {
          ++blind_nonzero;
        }
      }
    }
    if (t - cmd_at > 0.5) v = w = 0; /* the driver's command timeout */
    const double dt = t - last;
    last = t;
    x += v * cos(yaw) * dt;
    y += v * sin(yaw) * dt;
    yaw += w * dt;
    const int odom_on = odom_stops_at <= 0 || first_twist < 0 || t < first_twist + odom_stops_at ||
                        t >= first_twist + odom_stops_at + 3.0;
    if (t >= next_odom && odom_on) {
      next_odom += 0.05;
      nav_msgs_msg_dds__Odometry_ o;
      memset(&o, 0, sizeof o);
      stamp(&o.header.stamp, t);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.pose.pose.position.x = x;
      o.pose.pose.position.y = y;
      o.pose.pose.orientation.z = sin(yaw / 2);
      o.pose.pose.orientation.w = cos(yaw / 2);
      o.pose.covariance[0] = o.pose.covariance[7] = 0.01;
      o.pose.covariance[35] = 0.005;
      o.twist.twist.linear.x = v;
      o.twist.twist.angular.z = w;
      dds_write(odom_w, &o);
    }
    if (t >= next_scan) {
      next_scan += 0.1;
      sensor_msgs_msg_dds__LaserScan_ s;
      memset(&s, 0, sizeof s);
      stamp(&s.header.stamp, t);
      s.header.frame_id = "base_scan";
      s.angle_min = (float)(-M_PI / 2);
      s.angle_max = (float)(M_PI / 2);
      s.angle_increment = (float)(M_PI / (BEAMS - 1));
      s.scan_time = 0.1f;
      s.range_min = 0.05f;
      s.range_max = 10.0f;
      for (int i = 0; i < BEAMS; ++i) ranges[i] = wall_range(x, y, yaw + s.angle_min + i * s.angle_increment);
      s.ranges._buffer = ranges;
      s.ranges._length = s.ranges._maximum = BEAMS;
      dds_write(scan_w, &s);
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("twists %d nonzero %d\nblind_nonzero %d\nfinal %.3f %.3f %.3f\n", twists, nonzero, blind_nonzero, x, y, yaw);
  return nonzero > 0 ? 0 : 1;
}

static int listen_to(dds_entity_t p, const char* robot, double timeout_s) {
  dds_entity_t odom_r = endpoint(p, &nav_msgs_msg_dds__Odometry__desc, robot, "odom", 0, sensor_qos());
  dds_entity_t scan_r = endpoint(p, &sensor_msgs_msg_dds__LaserScan__desc, robot, "scan", 0, sensor_qos());
  dds_entity_t cmd_w = endpoint(p, &geometry_msgs_msg_dds__Twist__desc, robot, "cmd_vel", 1, default_qos());
  dds_qos_t* clock_qos = dds_create_qos(); /* rclcpp::ClockQoS */
  dds_qset_reliability(clock_qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(clock_qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t clock_r = endpoint(p, &rosgraph_msgs_msg_dds__Clock__desc, "", "clock", 0, clock_qos);
  dds_qos_t* map_qos = default_qos(); /* a map's subscriber: transient local, as the map server offers */
  dds_qset_durability(map_qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(map_qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t map_r = endpoint(p, &nav_msgs_msg_dds__OccupancyGrid__desc, "", "map", 0, map_qos);
  if (odom_r < 0 || scan_r < 0 || cmd_w < 0 || clock_r < 0 || map_r < 0) return 2;
  int seen_scan = 0, seen_clock = 0, seen_map = 0;
  double x0 = NAN, x = NAN;
  const double start = now_s();
  double next_cmd = start;
  while (now_s() - start < timeout_s && !(seen_scan && seen_clock && seen_map && x - x0 > 0.2)) {
    if (!isnan(x0) && now_s() >= next_cmd) { /* driven once its odometry is heard: the start is where it stood */
      next_cmd += 0.05;
      geometry_msgs_msg_dds__Twist_ c;
      memset(&c, 0, sizeof c);
      c.linear.x = 0.2;
      dds_write(cmd_w, &c);
    }
    dds_sample_info_t info;
    nav_msgs_msg_dds__Odometry_* o = NULL;
    void* os[1] = {NULL};
    while (dds_take(odom_r, os, &info, 1, 1) > 0) {
      o = os[0];
      if (info.valid_data) {
        if (isnan(x0)) {
          x0 = o->pose.pose.position.x;
          printf("odom frame=%s child=%s x=%.3f y=%.3f stamp=%d.%09u\n", o->header.frame_id, o->child_frame_id,
                 o->pose.pose.position.x, o->pose.pose.position.y, (int)o->header.stamp.sec,
                 (unsigned)o->header.stamp.nanosec);
        }
        x = o->pose.pose.position.x;
      }
      dds_return_loan(odom_r, os, 1);
      os[0] = NULL;
    }
    void* ss[1] = {NULL};
    if (!seen_scan && dds_take(scan_r, ss, &info, 1, 1) > 0) {
      sensor_msgs_msg_dds__LaserScan_* s = ss[0];
      if (info.valid_data) {
        printf("scan frame=%s beams=%u angle_min=%.4f angle_max=%.4f range_max=%.2f\n", s->header.frame_id,
               (unsigned)s->ranges._length, s->angle_min, s->angle_max, s->range_max);
        seen_scan = 1;
      }
      dds_return_loan(scan_r, ss, 1);
    }
    void* cs[1] = {NULL};
    if (!seen_clock && dds_take(clock_r, cs, &info, 1, 1) > 0) {
      rosgraph_msgs_msg_dds__Clock_* c = cs[0];
      if (info.valid_data) {
        printf("clock %d.%09u\n", (int)c->clock.sec, (unsigned)c->clock.nanosec);
        seen_clock = 1;
      }
      dds_return_loan(clock_r, cs, 1);
    }
    void* ms[1] = {NULL};
    if (!seen_map && dds_take(map_r, ms, &info, 1, 1) > 0) {
      nav_msgs_msg_dds__OccupancyGrid_* m = ms[0];
      if (info.valid_data) {
        unsigned occupied = 0;
        for (uint32_t i = 0; i < m->data._length; ++i) occupied += m->data._buffer[i] >= 65;
        printf("map frame=%s %ux%u res=%.3f origin=%.2f,%.2f occupied=%u\n", m->header.frame_id, (unsigned)m->info.width,
               (unsigned)m->info.height, m->info.resolution, m->info.origin.position.x, m->info.origin.position.y,
               occupied);
        seen_map = 1;
      }
      dds_return_loan(map_r, ms, 1);
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  printf("moved %.3f\n", isnan(x) ? 0.0 : x - x0);
  fflush(stdout);
  return seen_scan && seen_clock && seen_map && x - x0 > 0.2 ? 0 : 1;
}

/* Humble's layout under the wire name every distribution uses (a copy that outlives the topic). */
static const dds_topic_descriptor_t* humble_desc(void) {
  dds_topic_descriptor_t d = rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo__desc;
  d.m_typename = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
  void* copy = malloc(sizeof d);
  if (copy != NULL) memcpy(copy, &d, sizeof d);
  return copy;
}

#define PRINT_NODES(type_prefix)                                                                               \
  do {                                                                                                         \
    const type_prefix##ParticipantEntitiesInfo_* m = samples[0];                                              \
    for (uint32_t i = 0; info.valid_data && i < m->node_entities_info_seq._length; ++i) {                      \
      const type_prefix##NodeEntitiesInfo_* n = &m->node_entities_info_seq._buffer[i];                         \
      printf("node %s %s readers %u writers %u\n", n->node_namespace, n->node_name,                           \
             (unsigned)n->reader_gid_seq._length, (unsigned)n->writer_gid_seq._length);                        \
      if (strcmp(n->node_name, name) == 0 && n->reader_gid_seq._length > 0 && n->writer_gid_seq._length > 0) { \
        found = 1;                                                                                             \
      }                                                                                                        \
    }                                                                                                          \
  } while (0)

static int nodes(dds_entity_t p, const char* name, double timeout_s, int humble) {
  const dds_topic_descriptor_t* type = humble ? humble_desc() : &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc;
  if (type == NULL) return 2;
  dds_entity_t topic = dds_create_topic(p, type, "ros_discovery_info", NULL, NULL);
  dds_qos_t* q = default_qos();
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_entity_t reader = dds_create_reader(p, topic, q, NULL);
  dds_delete_qos(q);
  if (reader < 0) return 2;
  int found = 0;
  const double start = now_s();
  while (!found && now_s() - start < timeout_s) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    if (dds_take(reader, samples, &info, 1, 1) > 0) {
      if (humble) {
        PRINT_NODES(rmw_dds_common_humble_msg_dds__);
      } else {
        PRINT_NODES(rmw_dds_common_msg_dds__);
      }
      fflush(stdout);
      dds_return_loan(reader, samples, 1);
    } else {
      dds_sleepfor(DDS_MSECS(10));
    }
  }
  return found ? 0 : 1;
}

int main(int argc, char** argv) {
  const int is_base = argc >= 5 && argc <= 6 && strcmp(argv[1], "base") == 0;
  const int is_listen = argc == 5 && strcmp(argv[1], "listen") == 0;
  const int is_nodes = (argc == 5 || (argc == 6 && strcmp(argv[5], "humble") == 0)) && strcmp(argv[1], "nodes") == 0;
  if (!is_base && !is_listen && !is_nodes) {
    fprintf(stderr, "usage: %s base <domain> <ns> <seconds> [odom_stops_at]\n"
                    "       %s listen <domain> <robot> <timeout_s>\n"
                    "       %s nodes <domain> <name> <timeout_s> [humble]\n", argv[0], argv[0], argv[0]);
    return 2;
  }
  dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
  if (p < 0) return 2;
  const int rc = is_base     ? base(p, argv[3], atof(argv[4]), argc == 6 ? atof(argv[5]) : 0.0)
                 : is_listen ? listen_to(p, argv[3], atof(argv[4]))
                             : nodes(p, argv[3], atof(argv[4]), argc == 6);
  fflush(stdout);
  dds_delete(p);
  return rc;
}
