string task_id
string[] failed  # members on the robot that could not start, with why
