// objslam-live under faults (issue 16, items 3 and 4), end to end: the
// program runs as a child process on the video backend (a short MJPG file)
// or on a recorded synthetic sequence (`--camera dataset:DIR`, the `tiny`
// scene: 30 frames with depth), with faults injected at fixed frames by
// `--fault` (hal/fault_injection.hpp). Every count asserted is derived
// from the input (the dataset's rgb.txt, the plan) rather than typed in,
// and no test depends on timing: the slow detector's latency is the plan's
// simulated time, signals are raised at a known frame, and the one external
// SIGTERM lands while the camera is stalled for good, so wherever it lands
// the outcome is the same.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "io_test_util.hpp"
#include "test_support.hpp"

using objslam::test_io::TempDir;

namespace {

/// Runs `cmd` with stdout and stderr to `log`; the exit status.
int run(const std::string& cmd, const std::string& log) {
  const int r = std::system((cmd + " > '" + log + "' 2>&1").c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

/// The value of the "key value" line of stats.txt; fails the test without one.
long long stat(const std::string& stats, const std::string& key) {
  std::istringstream in(stats);
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, key.size() + 1, key + " ") == 0) return std::atoll(line.c_str() + key.size() + 1);
  FAIL("stats.txt has no '" << key << "' line:\n" << stats);
  return -1;
}

/// Time stamps (ns) of the dataset's frames, from its rgb.txt.
std::vector<long long> frame_times(const std::string& rgb_txt) {
  std::vector<long long> t;
  std::istringstream in(objslam::test::slurp(rgb_txt));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    t.push_back(std::llround(std::atof(line.c_str()) * 1e9));
  }
  return t;
}

std::size_t data_rows(const std::string& csv) {
  std::size_t n = 0;
  for (char ch : csv) n += ch == '\n';
  return n > 0 ? n - 1 : 0;  // minus the header
}

/// The `tiny` synthetic sequence (ds/) and an uninterrupted run on it
/// (full/: ground-truth odometry, checkpoints every 2 keyframes), made once
/// for the suite: every run of the program costs ~0.3 s of start-up (the
/// OpenCV, ONNX Runtime and libcamera libraries), so they are shared.
struct Bench {
  TempDir dir;
  std::string ds = dir.file("ds");
  std::vector<long long> t;
  Bench() {
    REQUIRE(run(q(OBJSLAM_EXE) + " synth --scene tiny --seed 1 --out " + q(ds), dir.file("synth.log")) == 0);
    t = frame_times(ds + "/rgb.txt");
    REQUIRE(t.size() >= 20);
    REQUIRE(live("full", "--checkpoint-every 2") == 0);
    REQUIRE(data_rows(read("full/map.csv")) > 0);
  }
  /// objslam-live on the sequence with ground-truth odometry and its
  /// detections; `extra` options; the exit status, its log in OUT.log.
  int live(const std::string& out, const std::string& extra) const {
    return run(q(OBJSLAM_LIVE_EXE) + " --camera " + q("dataset:" + ds) + " --odometry gt --out " + q(dir.file(out)) +
                   " " + extra,
               dir.file(out + ".log"));
  }
  int resume(const std::string& out, const std::string& extra = "") const {
    return run(q(OBJSLAM_LIVE_EXE) + " --camera " + q("dataset:" + ds) + " --odometry gt --resume " +
                   q(dir.file(out)) + " " + extra,
               dir.file(out + ".resume.log"));
  }
  std::string read(const std::string& f) const { return dir.read(f); }
};

const Bench& bench() {
  static const Bench b;
  return b;
}

}  // namespace

/// An n-frame MJPG/AVI video at 10 fps in a fresh folder (as
/// test_video_camera writes it); ok false when this OpenCV build cannot
/// write one.
struct Video {
  TempDir dir;
  std::string path = dir.file("v.avi");
  int n;
  bool ok = false;
  explicit Video(int frames) : n(frames) {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    ok = w.isOpened();
    for (int i = 0; ok && i < n; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * i, 100, 200 - 5 * i)));
  }
};

TEST_CASE("objslam-live: no depth, no odometry: said once, counted per frame") {
  const Video v(12);
  if (!v.ok) {
    WARN("skipped: this OpenCV build cannot write MJPG/AVI");
    return;
  }
  const TempDir& dir = v.dir;
  const int n = v.n;
  const std::string& video = v.path;
  const int status =
      run(q(OBJSLAM_LIVE_EXE) + " --camera " + q("video:" + video) + " --out " + q(dir.file("o")), dir.file("o.log"));
  const std::string log = dir.read("o.log");
  INFO(log);
  REQUIRE(status == 0);
  REQUIRE(log.find("warning: no odometry: the map is built with the camera held fixed") != std::string::npos);
  const std::string stats = dir.read("o/stats.txt");
  REQUIRE(stats.find("odometry none (camera held fixed)\n") != std::string::npos);
  REQUIRE(stat(stats, "frames") == n);
  REQUIRE(stat(stats, "frames_without_odometry") == n);
  // No "odometry mean 0.00 ms" line for a stage that never ran.
  REQUIRE(log.find("  odometry  mean") == std::string::npos);
}

TEST_CASE("objslam-live on a video: stall, duplicate and swap counted; a camera gone for good ends the run") {
  const Video v(12);
  if (!v.ok) {
    WARN("skipped: this OpenCV build cannot write MJPG/AVI");
    return;
  }
  const TempDir& dir = v.dir;
  const int n = v.n;
  const std::string& video = v.path;
  const std::string base = q(OBJSLAM_LIVE_EXE) + " --camera " + q("video:" + video) + " --out ";
  REQUIRE(run(base + q(dir.file("f")) + " --fault stall:3:2,dup:5,swap:8", dir.file("f.log")) == 0);
  INFO(dir.read("f.log"));
  const std::string s = dir.read("f/stats.txt");
  REQUIRE(stat(s, "camera_stalls") == 1);
  REQUIRE(stat(s, "camera_empty_reads") == 2);
  REQUIRE(stat(s, "frames_duplicate") == 1);
  REQUIRE(stat(s, "frames_out_of_order") == 1);
  REQUIRE(stat(s, "frames") == n - 1);
  // The camera stops after 4 frames and never comes back: after --stall-limit
  // empty reads the run stops (exit 2) with its outputs written.
  REQUIRE(run(base + q(dir.file("g")) + " --stall-limit 10 --fault stall:4:100", dir.file("g.log")) == 2);
  INFO(dir.read("g.log"));
  REQUIRE(dir.read("g.log").find("camera delivers no frames; stopping") != std::string::npos);
  const std::string g = dir.read("g/stats.txt");
  REQUIRE(stat(g, "frames") == 4);
  REQUIRE(stat(g, "camera_empty_reads") == 11);
  REQUIRE(stat(g, "camera_stalls") == 0);
  REQUIRE(dir.read("g/map.csv").compare(0, 3, "id,") == 0);
}

TEST_CASE("objslam-live: a stalled camera, a duplicated and a swapped frame are counted and the run goes on") {
  const Bench& b = bench();
  const long long n = static_cast<long long>(b.t.size());
  REQUIRE(b.live("f", "--fault stall:5:3,dup:8,swap:12") == 0);
  INFO(b.read("f.log"));
  const std::string s = b.read("f/stats.txt");
  REQUIRE(stat(s, "camera_stalls") == 1);
  REQUIRE(stat(s, "camera_empty_reads") == 3);
  REQUIRE(stat(s, "frames_duplicate") == 1);
  // Frame 13 comes before 12; 12 is then older than the last frame and skipped.
  REQUIRE(stat(s, "frames_out_of_order") == 1);
  REQUIRE(stat(s, "frames_read") == n + 1);
  REQUIRE(stat(s, "frames") == n - 1);
  // The run went on to the end of the sequence and mapped what the clean run mapped.
  REQUIRE(data_rows(b.read("f/map.csv")) == data_rows(b.read("full/map.csv")));
}

TEST_CASE("objslam-live: stale odometry is not used; the core holds the pose and bridges the gap") {
  const Bench& b = bench();
  REQUIRE(b.live("s", "--fault stale:10:3 --odometry-max-age-ms 1") == 0);
  INFO(b.read("s.log"));
  const std::string s = b.read("s/stats.txt");
  REQUIRE(stat(s, "odometry_stale") == 3);
  REQUIRE(stat(s, "frames_without_odometry") == 3);
  REQUIRE(stat(s, "core_odometry_gaps") == 1);
  REQUIRE(stat(s, "core_frames_held") == 3);
  REQUIRE(stat(s, "core_gaps_bridged") == 1);
  REQUIRE(stat(s, "frames") == static_cast<long long>(b.t.size()));
  // Held frames have no pose of their own: three fewer trajectory rows.
  REQUIRE(data_rows(b.read("s/trajectory.txt")) == b.t.size() - 3);
}

TEST_CASE("objslam-live: frames that arrive while a slow detector works are dropped and counted") {
  const Bench& b = bench();
  const long long latency_ms = 250;
  const std::size_t slow = 4;  // the 5th detector call; no frame is dropped before it
  REQUIRE(b.live("late", "--realtime --fault slow:" + std::to_string(slow) + ":" + std::to_string(latency_ms)) == 0);
  INFO(b.read("late.log"));
  long long late = 0;
  for (std::size_t i = slow + 1; i < b.t.size(); ++i) late += b.t[i] < b.t[slow] + latency_ms * 1000000;
  REQUIRE(late >= 2);  // the scene's frame period is well under the latency
  const std::string s = b.read("late/stats.txt");
  REQUIRE(stat(s, "frames_dropped_late") == late);
  REQUIRE(stat(s, "frames") == static_cast<long long>(b.t.size()) - late);
  // Without --realtime a file is not paced: every frame is processed.
  REQUIRE(b.live("all", "--fault slow:4:250") == 0);
  REQUIRE(stat(b.read("all/stats.txt"), "frames_dropped_late") == 0);
}

TEST_CASE("objslam-live: SIGTERM at a random frame leaves outputs eval reads, --resume ends with the same map") {
  const Bench& b = bench();
  const long long n = static_cast<long long>(b.t.size());
  std::mt19937 rng(16);
  const long long k = std::uniform_int_distribution<long long>(3, n - 3)(rng);
  INFO("SIGTERM before frame " << k);
  REQUIRE(b.live("cut", "--checkpoint-every 2 --fault signal:" + std::to_string(k) + ":TERM") == 0);
  INFO(b.read("cut.log"));
  REQUIRE(b.read("cut.log").find(std::to_string(k) + " frames (signal)") != std::string::npos);
  REQUIRE(stat(b.read("cut/stats.txt"), "signals") == 1);
  REQUIRE(b.read("cut/checkpoint/checkpoint.txt").find("journal_frames " + std::to_string(k) + "\n") != std::string::npos);

  REQUIRE(run(q(OBJSLAM_EXE) + " eval --run " + q(b.dir.file("cut")) + " --dataset " + q(b.ds) + " --json " +
                  q(b.dir.file("cut_eval.json")) + " --quiet",
              b.dir.file("cut_eval.log")) == 0);
  REQUIRE(b.read("cut_eval.log").find(": error:") == std::string::npos);

  REQUIRE(b.resume("cut", "--checkpoint-every 2") == 0);
  INFO(b.read("cut.resume.log"));
  REQUIRE(b.read("cut/map.csv") == b.read("full/map.csv"));
  REQUIRE(b.read("cut/trajectory.txt") == b.read("full/trajectory.txt"));
  const std::string s = b.read("cut/stats.txt");
  REQUIRE(stat(s, "frames_replayed") == k);
  REQUIRE(stat(s, "frames") == n);
  REQUIRE(stat(s, "resumes") == 1);
  REQUIRE(stat(s, "signals") == 1);  // the interrupted run's counts carry on
}

TEST_CASE("objslam-live: with depth, the RGB-D visual odometry; --resume reads the depth again, same map") {
  const Bench& b = bench();
  const long long n = static_cast<long long>(b.t.size());
  const std::string base = q(OBJSLAM_LIVE_EXE) + " --camera " + q("dataset:" + b.ds) + " --checkpoint-every 2 ";
  REQUIRE(run(base + "--out " + q(b.dir.file("vo_full")), b.dir.file("vo_full.log")) == 0);
  INFO(b.read("vo_full.log"));
  const std::string stats = b.read("vo_full/stats.txt");
  REQUIRE(stats.find("odometry rgbd-vo") != std::string::npos);
  REQUIRE(stat(stats, "frames") == n);
  REQUIRE(stat(stats, "frames_without_odometry") < n);
  REQUIRE(b.read("vo_full.log").find("no odometry") == std::string::npos);

  REQUIRE(run(base + "--out " + q(b.dir.file("vo_cut")) + " --fault signal:11:INT", b.dir.file("vo_cut.log")) == 0);
  REQUIRE(run(base + "--resume " + q(b.dir.file("vo_cut")), b.dir.file("vo_resume.log")) == 0);
  INFO(b.read("vo_resume.log"));
  REQUIRE(b.read("vo_resume.log").find("differed") == std::string::npos);
  REQUIRE(stat(b.read("vo_cut/stats.txt"), "frames_replayed") == 11);
  REQUIRE(b.read("vo_cut/map.csv") == b.read("vo_full/map.csv"));
  REQUIRE(b.read("vo_cut/trajectory.txt") == b.read("vo_full/trajectory.txt"));
}

TEST_CASE("objslam-live: SIGTERM from outside during a camera stall, then --resume") {
  const Bench& b = bench();
  const std::string out = b.dir.file("ext");
  // The camera stops for good after frame 15: the run cannot end before the
  // signal, wherever it lands.
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string log = b.dir.file("ext.log");
    std::freopen(log.c_str(), "w", stderr);
    const std::string cam = "dataset:" + b.ds;
    ::execl(OBJSLAM_LIVE_EXE, OBJSLAM_LIVE_EXE, "--camera", cam.c_str(), "--odometry", "gt", "--out", out.c_str(),
            "--checkpoint-every", "2", "--stall-limit", "0", "--fault", "stall:15:1000000000000", nullptr);
    std::_Exit(127);
  }
  // Wait (no time limit asserted) for the first checkpoint, then stop the run.
  const std::string manifest = out + "/checkpoint/checkpoint.txt";
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 120000 && !exited; ++i) {
    if (std::ifstream(manifest).good()) break;
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
    ::usleep(1000);
  }
  REQUIRE_FALSE(exited);
  REQUIRE(::kill(pid, SIGTERM) == 0);
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  INFO(b.read("ext.log"));
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  REQUIRE(b.read("ext.log").find("(signal)") != std::string::npos);
  REQUIRE(run(q(OBJSLAM_EXE) + " eval --run " + q(out) + " --dataset " + q(b.ds) + " --quiet", b.dir.file("e.log")) == 0);
  REQUIRE(b.resume("ext", "--checkpoint-every 2") == 0);
  INFO(b.read("ext.resume.log"));
  REQUIRE(b.read("ext/map.csv") == b.read("full/map.csv"));
}

TEST_CASE("objslam-live: --resume ignores a segment the manifest does not list, and names a bad line") {
  const Bench& b = bench();
  REQUIRE(b.live("orphan", "--checkpoint-every 2 --fault signal:12:TERM") == 0);
  REQUIRE(std::system(("cp -r " + q(b.dir.file("orphan")) + " " + q(b.dir.file("bad"))).c_str()) == 0);
  const std::string m = b.read("orphan/checkpoint/checkpoint.txt");
  const long long segs = stat(m, "segments");
  char next[48];
  std::snprintf(next, sizeof next, "journal-%06lld.txt", segs + 1);
  // A run killed between writing a segment and the manifest leaves an orphan.
  b.dir.write(std::string("orphan/checkpoint/") + next, "f half-writ");
  REQUIRE(b.resume("orphan") == 0);
  REQUIRE(b.read("orphan/map.csv") == b.read("full/map.csv"));

  std::string j = b.read("bad/checkpoint/journal-000001.txt");
  const std::size_t second = j.find('\n') + 1;
  j.insert(second, "x garbage\n");
  b.dir.write("bad/checkpoint/journal-000001.txt", j);
  REQUIRE(b.resume("bad") == 1);
  const std::string log = b.read("bad.resume.log");
  INFO(log);
  REQUIRE(log.find("checkpoint/journal-000001.txt:2: error: unknown line") != std::string::npos);
}
