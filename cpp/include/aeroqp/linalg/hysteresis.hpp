#pragma once
// Hysteretic activation of a two-sided limit (seed 002 eq 18), shared by the JointLimits task and the
// activation backend of the HQP solver.

namespace aeroqp::linalg {

/// seed 002 eq 18: the activation state (+1 upper limit active, -1 lower limit active, 0 inactive) after
/// one cycle, from the previous `state` and the room left before each limit (room_upper = limit_max -
/// sigma, room_lower = sigma - limit_min, same units as alpha and delta). An inactive limit activates when
/// its room drops to <= alpha (the upper side first); an active one is released once its room is >= delta.
/// delta > alpha avoids chatter.
inline int hysteresis_activation(int state, double room_upper, double room_lower, double alpha, double delta) {
  if (state == 0) {
    if (room_upper <= alpha) return 1;
    if (room_lower <= alpha) return -1;
    return 0;
  }
  if ((state > 0 && room_upper >= delta) || (state < 0 && room_lower >= delta)) return 0;
  return state;
}

}  // namespace aeroqp::linalg
