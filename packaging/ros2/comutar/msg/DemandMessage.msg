int32 CHECK=0
int32 RESERVE=1
int32 REPLY=2
int32 UPDATE=3
int32 RELEASE=4
int32 REVOKE=5

int32 kind  # (DemandKind: CHECK, RESERVE, REPLY, UPDATE, RELEASE, REVOKE)
string request_id  # "<sender>/<n>": a check or reserve and its reply
string sender
string owner  # the robot whose resources are demanded
string holder  # "<robot>/<action instance>"
DemandValue[] demands
bool admitted
string[] refusals
string[] explanations
string reason
