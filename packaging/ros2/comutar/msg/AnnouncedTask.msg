string task_id
string task_kind
string params_json  # the task's parameters as a JSON object
