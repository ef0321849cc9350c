#include "objslam/hal/fault_injection.hpp"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>

namespace objslam::hal {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) return out;
    b = e + 1;
  }
}

bool to_u64(const std::string& s, std::uint64_t* v) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18) return false;
  *v = std::strtoull(s.c_str(), nullptr, 10);
  return true;
}

struct KindSpec {
  const char* name;
  FaultEvent::Kind kind;
  const char* form;  ///< the usage shown on error; its ':' count is the arity
};
constexpr KindSpec kKinds[] = {
    {"stall", FaultEvent::Kind::kStall, "stall:F:N"},       {"dup", FaultEvent::Kind::kDuplicate, "dup:F"},
    {"swap", FaultEvent::Kind::kSwap, "swap:F"},            {"signal", FaultEvent::Kind::kSignal, "signal:F:TERM|INT"},
    {"slow", FaultEvent::Kind::kSlow, "slow:D:MS"},         {"stale", FaultEvent::Kind::kStale, "stale:O:N"},
};

}  // namespace

bool parse_fault_plan(const std::string& text, FaultPlan* plan, std::string* error) {
  plan->events.clear();
  if (text.empty()) return true;
  const std::vector<std::string> items = split(text, ',');
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::vector<std::string> f = split(items[i], ':');
    const KindSpec* spec = nullptr;
    for (const KindSpec& k : kKinds)
      if (f[0] == k.name) spec = &k;
    auto fail = [&](const std::string& why) {
      if (error) *error = "event " + std::to_string(i + 1) + " '" + items[i] + "': " + why;
      return false;
    };
    if (!spec) return fail("unknown fault (stall, dup, swap, signal, slow, stale)");
    const std::size_t arity = static_cast<std::size_t>(std::count(spec->form, spec->form + std::strlen(spec->form), ':'));
    FaultEvent ev;
    ev.kind = spec->kind;
    if (f.size() != arity + 1 || !to_u64(f[1], &ev.at)) return fail(std::string("wants ") + spec->form);
    if (spec->kind == FaultEvent::Kind::kSignal) {
      if (f[2] == "TERM") ev.arg = SIGTERM;
      else if (f[2] == "INT") ev.arg = SIGINT;
      else return fail(std::string("wants ") + spec->form);
    } else if (arity == 2 && (!to_u64(f[2], &ev.arg) || ev.arg == 0)) {
      return fail(std::string("wants ") + spec->form + " with a positive count");
    }
    plan->events.push_back(ev);
  }
  return true;
}

// ---- camera ----

FaultyCamera::FaultyCamera(Camera& inner, const FaultPlan& plan) : inner_(inner), plan_(plan) {}

bool FaultyCamera::pending(FaultEvent::Kind k, std::uint64_t at, FaultEvent* ev) const {
  for (const FaultEvent& e : plan_.events)
    if (e.kind == k && e.at == at) {
      if (ev) *ev = e;
      return true;
    }
  return false;
}

void FaultyCamera::hold(const RgbdFrame& f) {
  held_.frame = f;
  const ColourView& c = f.colour;
  if (c.valid()) {
    held_.colour.assign(c.data, c.data + c.stride_bytes * static_cast<std::size_t>(c.height));
    held_.frame.colour.data = held_.colour.data();
  }
  const DepthView& d = f.depth;
  if (d.kind != DepthView::Kind::kNone && d.data) {
    const auto* p = static_cast<const std::uint8_t*>(d.data);
    held_.depth.assign(p, p + d.stride_bytes * static_cast<std::size_t>(d.height));
    held_.frame.depth.data = held_.depth.data();
  }
}

bool FaultyCamera::read(RgbdFrame& f) {
  if (repeat_last_) {  // dup: the same frame again, its views still the inner camera's
    repeat_last_ = false;
    f = last_;
    ++counts_.duplicates;
    return true;
  }
  if (have_held_) {  // swap: the earlier frame, after the later one
    have_held_ = false;
    f = held_.frame;
  } else {
    FaultEvent ev;
    if (stall_done_at_ != delivered_ && pending(FaultEvent::Kind::kStall, delivered_, &ev)) {
      stall_done_at_ = delivered_;
      stall_left_ = ev.arg;
    }
    if (stall_left_ > 0) {
      --stall_left_;
      ++counts_.stalled_reads;
      return false;
    }
    if (signalled_at_ != delivered_ && pending(FaultEvent::Kind::kSignal, delivered_, &ev)) {
      signalled_at_ = delivered_;
      ++counts_.signals;
      std::raise(static_cast<int>(ev.arg));
    }
    if (!inner_.read(f)) return false;
    if (pending(FaultEvent::Kind::kSwap, delivered_)) {
      hold(f);
      if (inner_.read(f)) {
        have_held_ = true;
        ++counts_.swaps;
      } else {
        f = held_.frame;  // the stream ended: nothing to swap with
      }
    }
  }
  if (pending(FaultEvent::Kind::kDuplicate, delivered_)) {
    repeat_last_ = true;
    last_ = f;
  }
  ++delivered_;
  return true;
}

// ---- detector ----

bool FaultyDetector::detect(const RgbdFrame& frame, DetectionList& out) {
  last_latency_ns_ = 0;
  for (const FaultEvent& e : plan_.events)
    if (e.kind == FaultEvent::Kind::kSlow && e.at == calls_) {
      last_latency_ns_ += static_cast<std::int64_t>(e.arg) * 1000000;
      ++counts_.slow_calls;
    }
  ++calls_;
  return inner_.detect(frame, out);
}

// ---- odometry ----

bool FaultyOdometry::update(const RgbdFrame& frame, OdometryMeasurement& out) {
  const std::uint64_t c = calls_++;
  bool stale = false;
  for (const FaultEvent& e : plan_.events)
    if (e.kind == FaultEvent::Kind::kStale && c >= e.at && c - e.at < e.arg) stale = true;
  if (stale && have_last_) {
    out = last_;
    ++counts_.stale_calls;
    return last_ok_;
  }
  last_ok_ = inner_.update(frame, out);
  last_ = out;
  have_last_ = true;
  return last_ok_;
}

}  // namespace objslam::hal
