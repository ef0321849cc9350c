// `objslam priors generate` against a real local HTTP server (127.0.0.1,
// ephemeral port) started by the test and serving canned chat-completions
// answers. The server thread is bounded: it stops after its answers are
// served or after a few seconds without a connection.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "objslam/apps/commands.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/sim/priors_check.hpp"
#include "objslam/sim/llm.hpp"
#include "test_support.hpp"

using objslam::test::slurp;
using objslam::test::tmp_path;
using objslam::test::write_file;

namespace {

struct Canned {
  int status = 200;
  std::string body;
  bool stall = false;  ///< read the request, then send nothing (until the client gives up, <= 4 s)
};

class TestServer {
 public:
  explicit TestServer(std::vector<Canned> answers) : answers_(std::move(answers)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    REQUIRE(fd_ >= 0);
    int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(::listen(fd_, 8) == 0);
    socklen_t len = sizeof a;
    REQUIRE(::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~TestServer() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1/chat/completions"; }
  std::vector<std::string> requests() {
    std::lock_guard<std::mutex> l(m_);
    return requests_;
  }

 private:
  void run() {
    for (const Canned& c : answers_) {
      int cfd = -1;
      for (int waited = 0; waited < 8000 && !stop_; waited += 50) {  // <= 8 s per connection
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) > 0) {
          cfd = ::accept(fd_, nullptr, nullptr);
          break;
        }
      }
      if (cfd < 0) return;
      const std::string req = read_request(cfd);
      {
        std::lock_guard<std::mutex> l(m_);
        requests_.push_back(req);
      }
      if (c.stall) {
        for (int waited = 0; waited < 4000 && !stop_; waited += 50) {
          pollfd p{cfd, POLLIN, 0};
          if (::poll(&p, 1, 50) > 0) {
            char b[256];
            if (::recv(cfd, b, sizeof b, 0) <= 0) break;  // client closed
          }
        }
      } else {
        const std::string reason = c.status == 200 ? "OK" : "Error";
        const std::string resp = "HTTP/1.1 " + std::to_string(c.status) + " " + reason +
                                 "\r\nContent-Type: application/json\r\nContent-Length: " +
                                 std::to_string(c.body.size()) + "\r\nConnection: close\r\n\r\n" + c.body;
        std::size_t off = 0;
        while (off < resp.size()) {
          const ssize_t n = ::send(cfd, resp.data() + off, resp.size() - off, MSG_NOSIGNAL);
          if (n <= 0) break;
          off += static_cast<std::size_t>(n);
        }
      }
      ::close(cfd);
    }
  }
  static std::string read_request(int cfd) {
    std::string s;
    std::size_t need = std::string::npos;
    for (int waited = 0; waited < 4000; waited += 20) {
      pollfd p{cfd, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char b[4096];
      const ssize_t n = ::recv(cfd, b, sizeof b, 0);
      if (n <= 0) break;
      s.append(b, static_cast<std::size_t>(n));
      const std::size_t he = s.find("\r\n\r\n");
      if (he != std::string::npos && need == std::string::npos) {
        std::size_t cl = 0;
        const std::size_t k = s.find("Content-Length: ");
        if (k != std::string::npos && k < he) cl = std::strtoul(s.c_str() + k + 16, nullptr, 10);
        need = he + 4 + cl;
      }
      if (need != std::string::npos && s.size() >= need) break;
    }
    return s;
  }

  std::vector<Canned> answers_;
  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::vector<std::string> requests_;
};

std::string chat(const std::string& content) {
  nlohmann::json j = {{"id", "x"},
                      {"object", "chat.completion"},
                      {"choices",
                       {{{"index", 0},
                         {"message", {{"role", "assistant"}, {"content", content}}},
                         {"finish_reason", "stop"}}}}};
  return j.dump();
}

/// JSON body of a captured request.
nlohmann::json body_of(const std::string& req) {
  const std::size_t he = req.find("\r\n\r\n");
  return nlohmann::json::parse(he == std::string::npos ? std::string() : req.substr(he + 4), nullptr, false);
}


using Run = objslam::test::CommandRun;

const char* kSecret = "sk-test-SECRET-0123456789abcdef";

Run run_generate(const std::string& url, const std::string& vocab_file, const std::string& out_file,
                 std::vector<std::string> extra = {}) {
  ::setenv("OBJSLAM_TEST_KEY", kSecret, 1);
  std::vector<std::string> args = {"priors", "generate", "--vocab", vocab_file, "--endpoint", url,
                                   "--model", "test-model", "--api-key-env", "OBJSLAM_TEST_KEY",
                                   "--out", out_file};
  args.insert(args.end(), extra.begin(), extra.end());
  return objslam::test::run_captured(args, objslam::apps::priors_command);
}

const std::string kVocab = "chair\ndining table\ncup\n";
const std::string kGoodCsv =
    "object,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ndining table,1.6,0.9,0.75,1\ncup,0.09,0.09,0.1,2\n";
const std::string kOldTable = "# an existing good table\nobject,length,width,height,orientation\nchair,1,1,1,0\n";

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST_CASE("sha256 matches the FIPS 180-2 test vectors", "[llm]") {
  REQUIRE(objslam::sim::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  REQUIRE(objslam::sim::sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  REQUIRE(objslam::sim::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  REQUIRE(objslam::sim::sha256_hex(std::string(1000000, 'a')) ==
          "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("extract_csv tolerates prose and code fences", "[llm]") {
  const std::string a = "Sure! Here is the table:\n\n```csv\n" + kGoodCsv + "```\n\nLet me know if you need more.";
  REQUIRE(objslam::sim::extract_csv(a) == kGoodCsv);
  const std::string b = "Here you go:\n" + kGoodCsv + "\nThese are typical sizes.\n";
  REQUIRE(objslam::sim::extract_csv(b) == kGoodCsv);
  const std::string c = "```\nnot this one\n```\n```\n" + kGoodCsv + "```\n";
  REQUIRE(objslam::sim::extract_csv(c) == kGoodCsv);
  REQUIRE(objslam::sim::extract_csv("I cannot help with that.").empty());
  REQUIRE(objslam::sim::url_host("https://user:pw@api.example.com:8443/v1/chat") == "api.example.com:8443");
}

TEST_CASE("generate: correct answer; table written with provenance; key sent but never shown", "[llm]") {
  TestServer srv({{200, chat(kGoodCsv), false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  const Run r = run_generate(srv.url(), vf, of);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string table = slurp(of);
  REQUIRE(contains(table, "# model: test-model\n"));
  REQUIRE(contains(table, "# endpoint host: 127.0.0.1:"));
  REQUIRE(contains(table, "# date: "));
  // The prompt hash is that of what `priors prompt` prints for this vocabulary.
  char pbuf[2048];
  const std::size_t pn = objslam::sim::build_prompt(kVocab.data(), kVocab.size(), pbuf, sizeof pbuf);
  REQUIRE(pn > 0);
  REQUIRE(contains(table, "# prompt sha256: " + objslam::sim::sha256_hex(std::string(pbuf, pn)) + "\n"));
  REQUIRE(objslam::sim::check_against_vocab(table.data(), table.size(), kVocab.data(), kVocab.size(), nullptr,
                                                     nullptr) == objslam::Status::kOk);
  REQUIRE(contains(table, "\ndining table,1.6,0.9,0.75,1\n"));
  const auto reqs = srv.requests();
  REQUIRE(reqs.size() == 1);
  REQUIRE(contains(reqs[0], std::string("Authorization: Bearer ") + kSecret));
  const auto j = body_of(reqs[0]);
  REQUIRE(j["model"] == "test-model");
  REQUIRE(j["messages"][0]["content"] == std::string(pbuf, pn));
  REQUIRE_FALSE(contains(r.out + r.err + table, kSecret));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: renamed/missing objects, corrected on retry with the problems appended", "[llm]") {
  const std::string bad = "object,length,width,height,orientation\nChair,0.5,0.5,0.9,0\ncup,0.09,0.09,0.1,2\n";
  TestServer srv({{200, chat(bad), false}, {200, chat(kGoodCsv), false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  const Run r = run_generate(srv.url(), vf, of, {"--retries", "1"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto reqs = srv.requests();
  REQUIRE(reqs.size() == 2);
  const auto j = body_of(reqs[1]);
  REQUIRE(j["messages"].size() == 3);
  REQUIRE(j["messages"][1]["role"] == "assistant");
  REQUIRE(j["messages"][1]["content"] == bad);
  const std::string fb = j["messages"][2]["content"].get<std::string>();
  REQUIRE(contains(fb, "line 2: object 'Chair' is not in the vocabulary; did you mean 'chair'"));
  REQUIRE(contains(fb, "missing object 'dining table' (vocabulary line 2)"));
  REQUIRE(contains(fb, "answer has 2 objects, the vocabulary has 3"));
  REQUIRE(contains(slurp(of), "\nchair,0.5,0.5,0.9,0\n"));
  REQUIRE_FALSE(contains(r.out + r.err, kSecret));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: retries exhausted -> exit 1, existing table untouched", "[llm]") {
  const std::string bad = "object,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ncup,0.09,0.09,0.1,2\n";
  TestServer srv({{200, chat(bad), false}, {200, chat(bad), false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  write_file(of, kOldTable);
  const Run r = run_generate(srv.url(), vf, of, {"--retries", "1"});
  INFO(r.err);
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "batch 1/1: the answer is still invalid after 1 retry:"));
  REQUIRE(contains(r.err, "missing object 'dining table' (vocabulary line 2)"));
  REQUIRE(contains(r.err, "left untouched"));
  REQUIRE(srv.requests().size() == 2);
  REQUIRE(slurp(of) == kOldTable);
  REQUIRE_FALSE(contains(r.out + r.err, kSecret));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: answer wrapped in prose and code fences is accepted", "[llm]") {
  const std::string a = "Certainly! Here is the CSV:\n\n```csv\n" + kGoodCsv + "```\nThese are typical values.";
  TestServer srv({{200, chat(a), false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  const Run r = run_generate(srv.url(), vf, of);
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(srv.requests().size() == 1);
  REQUIRE(contains(slurp(of), "\ncup,0.09,0.09,0.1,2\n"));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: batches keep names exact and the vocabulary order", "[llm]") {
  const std::string vocab = "chair\ndining table\ncup\n";
  const std::string b1 = "object,length,width,height,orientation\ndining table,1.6,0.9,0.75,1\nchair,0.5,0.5,0.9,0\n";
  const std::string b2 = "object,length,width,height,orientation\ncup,0.09,0.09,0.1,2\n";
  TestServer srv({{200, chat(b1), false}, {200, chat(b2), false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, vocab);
  const Run r = run_generate(srv.url(), vf, of, {"--batch", "2"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto reqs = srv.requests();
  REQUIRE(reqs.size() == 2);
  const std::string p1 = body_of(reqs[0])["messages"][0]["content"].get<std::string>();
  const std::string p2 = body_of(reqs[1])["messages"][0]["content"].get<std::string>();
  REQUIRE(p1 == std::string(objslam::sim::kPriorsPrompt) + "\n\nchair\ndining table\n");
  REQUIRE(p2 == std::string(objslam::sim::kPriorsPrompt) + "\n\ncup\n");
  const std::string t = slurp(of);
  REQUIRE(contains(t, "object,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ndining table,1.6,0.9,0.75,1\ncup,"));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: HTTP 500 -> clear message, exit 1, table untouched", "[llm]") {
  TestServer srv({{500, "{\"error\":{\"message\":\"internal failure\",\"type\":\"server_error\"}}", false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  write_file(of, kOldTable);
  const Run r = run_generate(srv.url(), vf, of);
  INFO(r.err);
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "answered HTTP 500: internal failure"));
  REQUIRE(slurp(of) == kOldTable);
  REQUIRE_FALSE(contains(r.out + r.err, kSecret));
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: stalled connection -> timeout message, exit 1", "[llm]") {
  TestServer srv({{200, "", true}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  write_file(of, kOldTable);
  const Run r = run_generate(srv.url(), vf, of, {"--timeout", "1"});
  INFO(r.err);
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "timed out after 1 s"));
  REQUIRE(slurp(of) == kOldTable);
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: malformed JSON and a refusal -> clear messages, exit 1", "[llm]") {
  const std::string refusal =
      "{\"choices\":[{\"index\":0,\"message\":{\"role\":\"assistant\",\"content\":null,\"refusal\":\"I can't help "
      "with that.\"},\"finish_reason\":\"stop\"}]}";
  TestServer srv({{200, "{\"choices\": [ {\"message\": ", false}, {200, refusal, false}});
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  write_file(of, kOldTable);
  Run r = run_generate(srv.url(), vf, of);
  INFO(r.err);
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "malformed JSON in the response from 127.0.0.1:"));
  r = run_generate(srv.url(), vf, of);
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "the model refused: I can't help with that."));
  REQUIRE(slurp(of) == kOldTable);
  std::remove(vf.c_str());
  std::remove(of.c_str());
}

TEST_CASE("generate: missing API key variable and unreachable endpoint", "[llm]") {
  const std::string vf = tmp_path("vocab.txt"), of = tmp_path("priors.csv");
  write_file(vf, kVocab);
  ::unsetenv("OBJSLAM_TEST_NO_SUCH_KEY");
  const Run nokey = objslam::test::run_captured({"priors", "generate", "--vocab", vf, "--endpoint", "http://127.0.0.1:9/x",
                                                "--api-key-env", "OBJSLAM_TEST_NO_SUCH_KEY", "--out", of},
                                               objslam::apps::priors_command);
  REQUIRE(nokey.code == 1);
  REQUIRE(contains(nokey.err, "environment variable OBJSLAM_TEST_NO_SUCH_KEY is not set or empty"));
  // Port 9 (discard) on loopback: nothing listens, connection refused.
  const Run r = run_generate("http://127.0.0.1:9/x", vf, of, {"--timeout", "2"});
  REQUIRE(r.code == 1);
  REQUIRE(contains(r.err, "request to 127.0.0.1:9 failed"));
  REQUIRE_FALSE(objslam::test::path_exists(of));
  std::remove(vf.c_str());
}
