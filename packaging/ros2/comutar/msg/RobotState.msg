# A robot's state, on rt/comutar/robot_states (RELIABLE, TRANSIENT_LOCAL, the newest per
# robot), twice a second while it is on the market: what each action does, and each
# resource's load (the composition of every demand on it) with the demands that make it up,
# a teammate's among them. A dashboard or a tool reads it; nothing in the auction does.

string robot_id  # the key on the wire (@key in the IDL: one instance per robot); a .msg cannot say so, see docs/ros2.md
float64 mission_time
ActionStateInfo[] actions
ResourceState[] resources
uint32 sampled
uint32 outside
uint32 blocked
uint32 refused
uint32 admissible
string stopped_because  # empty unless the robot was told to stop
float64 footprint_radius  # m
