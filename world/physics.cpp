#include "world/physics.hpp"

#include <algorithm>
#include <cmath>

#include "bus/geometry.hpp"
#include "bus/portable_math.hpp"
#include "world/arena.hpp"

namespace pursuit::world {
namespace {

// cos and sin of the diagonal backward moves' direction relative to the heading (+-135 deg,
// "moving to the left / right behind").
constexpr double kBackDiagonalCos = -0.70710678118654752440;
constexpr double kBackDiagonalSin = 0.70710678118654752440;

}  // namespace

Motion kinematics(const WorldParams& params, const RobotTruth& robot, const RobotMove& move) {
  const bool chaser = robot.role == bus::Role::kChaser;
  const double forward = chaser ? params.chaser_speed : params.escapee_speed;
  const double backward = chaser ? params.chaser_backward_speed : params.escapee_backward_speed;
  const double turn_limit = chaser ? params.chaser_turn_step : params.escapee_max_turn;
  double heading = robot.pose.heading;
  double speed = 0.0;
  double along_cos = 1.0;  // direction of travel relative to the (new) heading
  double along_sin = 0.0;
  double direction = 1.0;
  switch (move.move) {
    case bus::Move::kForward:
      speed = forward;
      break;
    case bus::Move::kStop:
      break;
    case bus::Move::kTurnLeft:
      heading += turn_limit;
      break;
    case bus::Move::kTurnRight:
      heading -= turn_limit;
      break;
    case bus::Move::kBackward:
      speed = backward;
      along_cos = -1.0;
      direction = -1.0;
      break;
    case bus::Move::kLeftBack:
      speed = backward;
      along_cos = kBackDiagonalCos;
      along_sin = kBackDiagonalSin;
      direction = -1.0;
      break;
    case bus::Move::kRightBack:
      speed = backward;
      along_cos = kBackDiagonalCos;
      along_sin = -kBackDiagonalSin;
      direction = -1.0;
      break;
    case bus::Move::kSteer: {
      const double turn = std::isfinite(move.turn) ? move.turn : 0.0;
      heading += std::clamp(turn, -turn_limit, turn_limit);
      speed = forward;
      break;
    }
    default:
      break;  // an unknown move is a stop (the node rejects it before it gets here)
  }
  Motion m;
  // Most moves leave the heading in range; skip the fmod then.
  m.heading = heading > -bus::kPi && heading <= bus::kPi ? heading : bus::wrap_angle(heading);
  m.direction = direction;
  if (m.heading == robot.trig_heading) {
    m.heading_cos = robot.heading_cos;
    m.heading_sin = robot.heading_sin;
  } else {
    const bus::pmath::SinCos sc = bus::pmath::sin_cos(m.heading);
    m.heading_cos = sc.cos;
    m.heading_sin = sc.sin;
  }
  if (speed > 0.0) {
    // The travel direction is the heading rotated by (along_cos, along_sin).
    const double ux = m.heading_cos * along_cos - m.heading_sin * along_sin;
    const double uy = m.heading_cos * along_sin + m.heading_sin * along_cos;
    m.dx = speed * ux;
    m.dy = speed * uy;
  }
  return m;
}

bus::Contact contact_change(bool was_touching, bool touching) {
  if (touching) return was_touching ? bus::Contact::kRepeated : bus::Contact::kFirst;
  return was_touching ? bus::Contact::kFreed : bus::Contact::kNone;
}

bool touches_wall(const WorldParams& params, const bus::Point& p) {
  const double reach = params.robot_radius + kTouchGap;
  if (p.x <= reach || p.y <= reach || params.arena_width - p.x <= reach ||
      params.arena_height - p.y <= reach) {
    return true;
  }
  const double reach2 = reach * reach;
  for (const bus::Rect& o : params.obstacles) {
    const double dx = std::max({o.x - p.x, 0.0, p.x - (o.x + o.width)});
    const double dy = std::max({o.y - p.y, 0.0, p.y - (o.y + o.height)});
    if (dx * dx + dy * dy <= reach2) return true;
  }
  return false;
}

StepEvents step(const WorldParams& params, WorldState& state, const Moves& moves) {
  StepEvents events;
  if (state.round_over) {
    events.round_over = true;
    events.captured = state.captured;
    events.captor = state.captor;
    events.cycles = state.cycle;
    return events;
  }
  const int n = state.robot_count;
  for (int i = 0; i < n; ++i) {
    RobotTruth& robot = state.robots[i];
    const Motion m = kinematics(params, robot, moves[i]);
    robot.pose.heading = m.heading;
    robot.trig_heading = m.heading;
    robot.heading_cos = m.heading_cos;
    robot.heading_sin = m.heading_sin;
    const double f = free_fraction(params, state, i, m.dx, m.dy);
    const double x0 = robot.pose.x;
    const double y0 = robot.pose.y;
    // The same expression free_fraction verified, so the end point is exactly the free one.
    robot.pose.x = x0 + f * m.dx;
    robot.pose.y = y0 + f * m.dy;
    robot.speed = m.direction * f * std::sqrt(m.dx * m.dx + m.dy * m.dy);
    if (f < 1.0) events.blocked |= 1u << i;
  }

  const double touch = 2.0 * params.robot_radius + kTouchGap;
  const double touch2 = touch * touch;
  const double capture2 = params.capture_distance * params.capture_distance;
  const bus::Point escapee = bus::position(state.robots[0].pose);
  double captor_distance = 0.0;
  for (int i = 0; i < n; ++i) {
    RobotTruth& robot = state.robots[i];
    const bus::Point p = bus::position(robot.pose);
    const bool wall = touches_wall(params, p);
    bool mate = false;
    for (int j = 1; j < n && !mate; ++j) {  // teammates are chasers; for the escapee, any chaser
      const double dx = state.robots[j].pose.x - p.x;
      const double dy = state.robots[j].pose.y - p.y;
      mate = j != i && dx * dx + dy * dy <= touch2;
    }
    // Squared distances decide; the order of chasers at equal distance stays by id.
    const double ex = p.x - escapee.x;
    const double ey = p.y - escapee.y;
    const double to_escapee = i == 0 ? 0.0 : ex * ex + ey * ey;
    robot.wall_contact = contact_change(robot.wall_touch, wall);
    robot.teammate_contact = contact_change(robot.mate_touch, mate);
    robot.wall_touch = wall;
    robot.mate_touch = mate;
    robot.escapee_touch = i != 0 && to_escapee <= touch2;
    // Capture: the nearest chaser within capture distance; strict < keeps the lowest id on ties.
    if (i != 0 && to_escapee <= capture2 &&
        (!events.captured || to_escapee < captor_distance)) {
      events.captured = true;
      events.captor = robot.id;
      captor_distance = to_escapee;
    }
  }

  state.cycle++;
  events.cycles = state.cycle;
  if (events.captured || state.cycle >= params.max_cycles) {
    events.round_over = true;
    state.round_over = true;
    state.captured = events.captured;
    state.captor = events.captor;
  }
  return events;
}

}  // namespace pursuit::world
