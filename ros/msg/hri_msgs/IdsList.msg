# The ids of the people (faces, bodies, persons) tracked now.
std_msgs/Header header
string[] ids
