#include "bus/receive_faults.hpp"

namespace pursuit::bus {

void ReceiveFaults::set(const FaultParams& faults) {
  faults_ = faults;
  active_ = faults_.any();
  if (active_ && !lines_) lines_ = std::make_unique<Lines>();
}

int ReceiveFaults::held() const {
  if (!lines_) return 0;
  return lines_->observation.size() + lines_->report.size() + lines_->action.size() +
         lines_->state.size();
}

void ReceiveFaults::receive(const Observation& msg, Counters& counters, FaultSink& sink, const Origin& origin) {
  if (!active_) {
    sink.from(origin);
    return sink.deliver(msg);
  }
  apply(Topic::kObservation, kWorldId, msg, origin, lines_->observation, counters, sink);
}

void ReceiveFaults::receive(const TeamReport& msg, Counters& counters, FaultSink& sink, const Origin& origin) {
  if (!active_) {
    sink.from(origin);
    return sink.deliver(msg);
  }
  apply(Topic::kReport, msg.robot_id, msg, origin, lines_->report, counters, sink);
}

void ReceiveFaults::receive(const Action& msg, Counters& counters, FaultSink& sink, const Origin& origin) {
  if (!active_) {
    sink.from(origin);
    return sink.deliver(msg);
  }
  apply(Topic::kAction, msg.robot_id, msg, origin, lines_->action, counters, sink);
}

void ReceiveFaults::receive(const WorldState& msg, Counters& counters, FaultSink& sink, const Origin& origin) {
  if (!active_) {
    sink.from(origin);
    return sink.deliver(msg);
  }
  apply(Topic::kState, kWorldId, msg, origin, lines_->state, counters, sink);
}

template <class T, class Line>
void ReceiveFaults::apply(Topic topic, int32_t sender, const T& msg, const Origin& origin, Line& line,
                          Counters& counters, FaultSink& sink) {
  release_due(msg.round, msg.cycle, sink);
  const FaultDecision d = decide_fault(faults_, topic, sender, self_, msg.round, msg.cycle);
  if (d.drop) {
    counters.dropped(topic, sender);
    sink.lost(Lost{topic, sender, msg.round, msg.cycle, LossKind::kDropped});
    return;
  }
  if (d.delay_cycles > 0) {
    if (line.hold(msg, sender, msg.round, msg.cycle, d.delay_cycles, origin)) {
      counters.delayed(topic, sender);
      sink.lost(Lost{topic, sender, msg.round, msg.cycle, LossKind::kDelayed});
    } else {
      counters.dropped(topic, sender);
      sink.lost(Lost{topic, sender, msg.round, msg.cycle, LossKind::kDropped});
    }
    return;
  }
  sink.from(origin);
  sink.deliver(msg);
  if (d.duplicate) {
    counters.duplicated(topic, sender);
    sink.from(origin);
    sink.deliver(msg);
  }
}

void ReceiveFaults::release_due(uint32_t round, uint32_t cycle, FaultSink& sink) {
  if (held() == 0) return;
  // Due samples go out in topic order, before the sample that released them (as in LocalBus).
  auto deliver = [&sink](const auto& m, int32_t, const Origin& origin) {
    sink.from(origin);
    sink.deliver(m);
  };
  lines_->observation.release_due(round, cycle, deliver);
  lines_->report.release_due(round, cycle, deliver);
  lines_->action.release_due(round, cycle, deliver);
  lines_->state.release_due(round, cycle, deliver);
}

}  // namespace pursuit::bus
