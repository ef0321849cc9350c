#pragma once
// The ROS suites' processes: a ROS master of their own on loopback at a free
// port, the node and rosbag's player as child processes, each in a process
// group of its own that is ended (SIGINT, then SIGKILL after a grace time)
// when its Child goes out of scope - also when a REQUIRE fails - and killed
// by the kernel if the suite itself dies (PR_SET_PDEATHSIG), so that no
// process outlives a run.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <ros/network.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <xmlrpcpp/XmlRpcClient.h>

namespace objslam::test_ros {

/// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then released).
inline int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t n = sizeof a;
  int port = -1;
  if (s >= 0 && ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n) == 0)
    port = ntohs(a.sin_port);
  if (s >= 0) ::close(s);
  return port;
}

class Child {
 public:
  /// Starts argv[0] with argv, stdout and stderr to `log`.
  Child(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      // Not the suite's own sockets (its ROS node's listening ports): a child
      // holding them would accept connections meant for the suite.
      for (int i = 3; i < 4096; ++i) ::close(i);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);  // also here: no race with the child's own call
  }
  ~Child() { stop(SIGINT, 10.0); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() {
    if (pid_ <= 0 || reaped_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      reaped_ = true;
      status_ = st;
      end_group();
      return false;
    }
    return true;
  }
  /// The exit code once it has exited within timeout_s; -1 on a time-out, -2 on a signal.
  int wait_exit(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -2;
  }
  /// `sig` to the process group, SIGKILL after grace_s; the exit code as wait_exit's.
  int stop(int sig, double grace_s) {
    if (pid_ <= 0) return -2;
    if (!reaped_) {
      ::kill(-pid_, sig);
      const int code = wait_exit(grace_s);
      if (code != -1) return code;
      ::kill(-pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      reaped_ = true;
      status_ = st;
      return -2;
    }
    end_group();
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -2;
  }

 private:
  // Whatever the leader left in its group (none of these programs forks, but a
  // helper of a later Debian version might) goes with it.
  void end_group() { ::kill(-pid_, SIGKILL); }

  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// A ROS master of this suite alone (rosmaster --core, loopback, a free
/// port), and this process as a ROS node on it.
class Master {
 public:
  explicit Master(const std::string& dir) {
    port_ = free_loopback_port();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port_);
    // Every process of the suite (this one, the node, the player) talks to
    // this master only, over loopback, and logs into the suite's folder.
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", (dir + "/ros_home").c_str(), 1);
    ::setenv("ROS_LOG_DIR", (dir + "/ros_log").c_str(), 1);
    master_ = std::make_unique<Child>(std::vector<std::string>{ROSMASTER_EXE, "--core", "-p", std::to_string(port_)},
                                      dir + "/rosmaster.log");
    int argc = 0;
    ros::init(argc, nullptr, "objslam_ros_suite", ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!ros::master::check() && master_->running() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    up_ = ros::master::check();
  }
  ~Master() {
    if (ros::isStarted()) ros::shutdown();
    master_.reset();
  }
  bool up() const { return up_; }
  int port() const { return port_; }

 private:
  int port_ = -1;
  bool up_ = false;
  std::unique_ptr<Child> master_;
};

/// `cmd` through the shell, its output to `log`; its exit code.
inline int run(const std::string& cmd, const std::string& log) {
  const int r = std::system((cmd + " > '" + log + "' 2>&1").c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}

/// Calls a std_srvs/Trigger service; its success, with its message in *message.
inline bool call_trigger(const std::string& service, std::string* message) {
  std_srvs::Trigger t;
  if (!ros::service::call(service, t)) {
    *message = "no answer from " + service;
    return false;
  }
  *message = t.response.message;
  return t.response.success;
}

/// The topics of `bag` that `subscriber` subscribes to, as the master knows
/// its subscriptions (getSystemState; node names with their leading '/').
inline std::set<std::string> subscribed_bag_topics(const std::string& bag, const std::string& subscriber) {
  std::set<std::string> in_bag, both;
  {
    rosbag::Bag b(bag, rosbag::bagmode::Read);
    rosbag::View v(b);
    for (const rosbag::ConnectionInfo* c : v.getConnections()) in_bag.insert(c->topic);
  }
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false)) return both;
  for (int i = 0; i < payload[1].size(); ++i) {
    const std::string topic = payload[1][i][0];
    XmlRpc::XmlRpcValue& nodes = payload[1][i][1];
    for (int k = 0; k < nodes.size(); ++k)
      if (in_bag.count(topic) && static_cast<std::string>(nodes[k]) == subscriber) both.insert(topic);
  }
  return both;
}

/// The topics on which `publisher` has an outgoing connection to
/// `subscriber`, as `publisher`'s own slave API says (getBusInfo): what it
/// will deliver to it from its next message on.
inline std::set<std::string> connected_topics(const std::string& publisher, const std::string& subscriber) {
  std::set<std::string> topics;
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = publisher;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::master::execute("lookupNode", args, result, payload, false) ||
      !ros::network::splitURI(static_cast<std::string>(payload), host, port))
    return topics;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue bargs, bus;
  bargs[0] = ros::this_node::getName();
  if (!client.execute("getBusInfo", bargs, bus) || bus.getType() != XmlRpc::XmlRpcValue::TypeArray || bus.size() < 3)
    return topics;
  XmlRpc::XmlRpcValue& links = bus[2];
  for (int i = 0; i < links.size(); ++i)  // [id, destination, direction, transport, topic, ...]
    if (links[i].size() >= 5 && static_cast<std::string>(links[i][2]) == "o" &&
        static_cast<std::string>(links[i][1]) == subscriber)
      topics.insert(static_cast<std::string>(links[i][4]));
  return topics;
}

/// rosbag's player on the whole `bag` (`extra` options before it), started
/// paused and set going once it is connected to `node` ("/objslam_ros") on
/// every topic of the bag that the node subscribes to: --wait-for-subscribers
/// would be satisfied by any listener (this suite's own), and a message
/// published before the node's connection is up never reaches it. The topics
/// come from the bag, not from what the player has advertised so far (it
/// offers its pause service before it advertises them). The player, or null
/// with *why when it could not be set going within timeout_s.
inline std::unique_ptr<Child> play_to(const std::string& node, const std::string& bag, const std::string& log,
                                      std::string* why, std::vector<std::string> extra = {}, double timeout_s = 60) {
  static int n = 0;
  const std::string name = "objslam_suite_player_" + std::to_string(::getpid()) + "_" + std::to_string(++n);
  std::vector<std::string> argv{ROSBAG_PLAY_EXE, "__name:=" + name, "--pause", "-q"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  argv.push_back(bag);
  auto player = std::make_unique<Child>(argv, log);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  const std::string pause = "/" + name + "/pause_playback";
  if (!ros::service::waitForService(pause, ros::Duration(timeout_s))) return *why = "no " + pause, nullptr;
  const std::set<std::string> want = subscribed_bag_topics(bag, node);
  std::set<std::string> have;
  while (std::chrono::steady_clock::now() < end) {
    have = connected_topics("/" + name, node);
    bool all = !want.empty();
    for (const auto& t : want) all = all && have.count(t) > 0;
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polling two XML-RPC servers: nothing to wait on
  }
  std::string missing;
  for (const auto& t : want)
    if (!have.count(t)) missing += " " + t;
  if (want.empty() || !missing.empty())
    return *why = "the player is not connected to " + node + " on" + (want.empty() ? std::string(" any topic") : missing),
           nullptr;
  // Until the player has entered its paused loop, it answers "already" (not
  // paused yet, then it pauses itself): asked again until it goes.
  std_srvs::SetBool go;
  go.request.data = false;  // not paused
  while (true) {
    if (!ros::service::call(pause, go)) return *why = pause + " did not answer", nullptr;
    if (go.response.success) return player;
    if (std::chrono::steady_clock::now() > end) return *why = pause + ": " + go.response.message, nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// The number after `key` in text ("frames processed 12, ..."), or -1.
inline long count_after(const std::string& text, const std::string& key) {
  const std::size_t p = text.find(key);
  if (p == std::string::npos) return -1;
  return std::strtol(text.c_str() + p + key.size(), nullptr, 10);
}

}  // namespace objslam::test_ros
