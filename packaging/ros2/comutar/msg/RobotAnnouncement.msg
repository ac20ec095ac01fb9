# Published by every robot with TRANSIENT_LOCAL durability on rt/comutar/robots.

string robot_id
builtin_interfaces/Time stamp
ActionInfo[] actions
ResourceInfo[] resources
string comutar_version  # the framework the robot runs, e.g. "0.1.0"
