// The fault-injecting hal wrapper (hal/fault_injection.hpp): each fault
// happens exactly where the plan puts it, and the frames handed out are the
// inner camera's (a swapped frame keeps its own pixels after the inner
// camera has overwritten its buffer).
#include <catch2/catch.hpp>

#include <csignal>
#include <string>
#include <vector>

#include "objslam/hal/fault_injection.hpp"

using namespace objslam::hal;

namespace {

/// n frames, 100 ms apart; one pixel buffer reused by every read (as a
/// device's buffer is), its first byte the frame index.
class ScriptedCamera final : public Camera {
 public:
  explicit ScriptedCamera(int n) : n_(n), pixels_(4 * 4 * 3, 0) {}
  int start() override { return 0; }
  void stop() override {}
  bool read(RgbdFrame& f) override {
    if (next_ >= n_) return false;
    pixels_[0] = static_cast<std::uint8_t>(next_);
    f.t_ns = next_ * 100000000LL;
    f.sequence = static_cast<std::uint64_t>(next_);
    f.colour = {ColourView::Format::kRGB8, pixels_.data(), 4, 4, 12};
    ++next_;
    return true;
  }
  bool at_end() const override { return next_ >= n_; }
  CameraStats stats() const override { return {}; }
  const char* name() const override { return "scripted"; }

 private:
  int n_, next_ = 0;
  std::vector<std::uint8_t> pixels_;
};

class CountingOdometry final : public OdometrySource {
 public:
  bool update(const RgbdFrame& f, OdometryMeasurement& m) override {
    m.t_ns = f.t_ns;
    m.valid = true;
    return true;
  }
  const char* name() const override { return "counting"; }
};

class NullDetector final : public Detector {
 public:
  bool detect(const RgbdFrame&, DetectionList&) override { return true; }
  const char* name() const override { return "null"; }
};

FaultPlan plan_of(const std::string& text) {
  FaultPlan p;
  std::string err;
  INFO(err);
  REQUIRE(parse_fault_plan(text, &p, &err));
  return p;
}

/// Reads until the stream ends; "seq(first pixel)" per frame, "-" per empty read.
std::string drain(Camera& cam) {
  std::string s;
  RgbdFrame f;
  for (int guard = 0; guard < 100 && !cam.at_end(); ++guard) {
    if (cam.read(f))
      s += std::to_string(f.sequence) + "(" + std::to_string(f.colour.data[0]) + ") ";
    else
      s += "- ";
  }
  return s;
}

volatile std::sig_atomic_t g_got = 0;
void on_sig(int s) { g_got = s; }

}  // namespace

TEST_CASE("fault plan grammar: good plans parse, bad ones name the event") {
  FaultPlan p = plan_of("stall:10:5,dup:3,swap:7,slow:12:250,stale:20:4,signal:25:TERM");
  REQUIRE(p.events.size() == 6);
  REQUIRE(p.events[0].kind == FaultEvent::Kind::kStall);
  REQUIRE(p.events[0].at == 10);
  REQUIRE(p.events[0].arg == 5);
  REQUIRE(p.events[3].arg == 250);
  REQUIRE(p.events[5].arg == static_cast<std::uint64_t>(SIGTERM));
  std::string err;
  REQUIRE_FALSE(parse_fault_plan("dup:3,swap", &p, &err));
  REQUIRE(err == "event 2 'swap': wants swap:F");
  REQUIRE_FALSE(parse_fault_plan("stall:1:0", &p, &err));
  REQUIRE(err == "event 1 'stall:1:0': wants stall:F:N with a positive count");
  REQUIRE_FALSE(parse_fault_plan("freeze:1", &p, &err));
  REQUIRE(err.find("unknown fault") != std::string::npos);
  REQUIRE_FALSE(parse_fault_plan("signal:4:HUP", &p, &err));
}

TEST_CASE("faulty camera: stall, duplicate and swap where the plan says") {
  ScriptedCamera inner(6);
  FaultyCamera cam(inner, plan_of("stall:2:3,dup:1,swap:3"));
  // Frame 1 twice; the stall at position 2 (a duplicate is no new position)
  // is 3 empty reads, then 2; 4 before 3, with 3's own pixels.
  REQUIRE(drain(cam) == "0(0) 1(1) 1(1) - - - 2(2) 4(4) 3(3) 5(5) ");
  REQUIRE(cam.injected().stalled_reads == 3);
  REQUIRE(cam.injected().duplicates == 1);
  REQUIRE(cam.injected().swaps == 1);
  RgbdFrame f;
  REQUIRE_FALSE(cam.read(f));
  REQUIRE(cam.at_end());
}

TEST_CASE("faulty camera: a swap at the last frame delivers it alone") {
  ScriptedCamera inner(3);
  FaultyCamera cam(inner, plan_of("swap:2"));
  REQUIRE(drain(cam) == "0(0) 1(1) 2(2) ");
  REQUIRE(cam.injected().swaps == 0);
}

TEST_CASE("faulty camera: the signal is raised before the frame it names") {
  struct sigaction sa {}, old {};
  sa.sa_handler = on_sig;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old);
  g_got = 0;
  ScriptedCamera inner(4);
  FaultyCamera cam(inner, plan_of("signal:2:INT"));
  RgbdFrame f;
  REQUIRE(cam.read(f));
  REQUIRE(cam.read(f));
  REQUIRE(g_got == 0);
  REQUIRE(cam.read(f));
  REQUIRE(g_got == SIGINT);
  REQUIRE(f.sequence == 2);
  REQUIRE(cam.injected().signals == 1);
  sigaction(SIGINT, &old, nullptr);
}

TEST_CASE("faulty detector reports its added latency; faulty odometry repeats a stale measurement") {
  NullDetector nd;
  FaultyDetector det(nd, plan_of("slow:1:250"));
  RgbdFrame f;
  DetectionList dl;
  REQUIRE(det.detect(f, dl));
  REQUIRE(det.last_latency_ns() == 0);
  REQUIRE(det.detect(f, dl));
  REQUIRE(det.last_latency_ns() == 250000000);
  REQUIRE(det.detect(f, dl));
  REQUIRE(det.last_latency_ns() == 0);
  REQUIRE(det.injected().slow_calls == 1);

  CountingOdometry co;
  FaultyOdometry odo(co, plan_of("stale:2:2"));
  std::vector<std::int64_t> stamps;
  for (int i = 0; i < 5; ++i) {
    f.t_ns = i * 100;
    OdometryMeasurement m;
    REQUIRE(odo.update(f, m));
    stamps.push_back(m.t_ns);
  }
  REQUIRE(stamps == std::vector<std::int64_t>{0, 100, 100, 100, 400});
  REQUIRE(odo.injected().stale_calls == 2);
}
