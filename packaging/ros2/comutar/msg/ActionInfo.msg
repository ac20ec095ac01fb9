string instance  # instance name on the robot
string action  # action type
string[] output_types
string[] tasks
ParamInfo[] task_params  # when `tasks` is not empty: what a task may set
