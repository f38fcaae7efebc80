# quadrotor_msgs/PositionCommand: the command Ego-planner's and Fast-planner's position
# controllers take. The field list (names, types, constants) is what its MD5 is computed from;
# tests/ros checks it equals 4712f0609ca29a79af79a35ca3e3967a, the MD5 those controllers use.
std_msgs/Header header
geometry_msgs/Point position
geometry_msgs/Vector3 velocity
geometry_msgs/Vector3 acceleration
float64 yaw
float64 yaw_dot
float64[3] kx
float64[3] kv

uint32 trajectory_id

uint8 TRAJECTORY_STATUS_EMPTY = 0
uint8 TRAJECTORY_STATUS_READY = 1
uint8 TRAJECTORY_STATUS_COMPLETED = 3
uint8 TRAJECTROY_STATUS_ABORT = 4
uint8 TRAJECTORY_STATUS_ILLEGAL_START = 5
uint8 TRAJECTORY_STATUS_ILLEGAL_FINAL = 6
uint8 TRAJECTORY_STATUS_IMPOSSIBLE = 7

# (trajectory_id counts from 1, so that 0 means none)
uint8 trajectory_flag
