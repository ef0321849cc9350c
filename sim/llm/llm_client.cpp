// LLM priors generation: HTTP (libcurl), chat-completions JSON (nlohmann),
// CSV extraction, validation with feedback, batching. See llm.hpp.
#include <curl/curl.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/llm.hpp"
#include "objslam/sim/priors_check.hpp"

namespace objslam::sim {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string rtrim_cr(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  return s;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find('\n', start);
    if (end == std::string::npos) end = s.size();
    out.push_back(rtrim_cr(s.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

bool is_header_line(const std::string& l) {
  const std::string t = lower(trim(l));
  return t.rfind("object,", 0) == 0 || t.rfind("\"object\",", 0) == 0 || t.rfind("object ,", 0) == 0;
}

std::size_t commas(const std::string& l) { return static_cast<std::size_t>(std::count(l.begin(), l.end(), ',')); }

/// From a list of lines: header and the data lines after it.
std::string csv_from_lines(const std::vector<std::string>& ls) {
  std::size_t h = ls.size();
  for (std::size_t i = 0; i < ls.size(); ++i)
    if (is_header_line(ls[i])) {
      h = i;
      break;
    }
  std::string out;
  if (h < ls.size()) {
    out = trim(ls[h]) + "\n";
    for (std::size_t i = h + 1; i < ls.size(); ++i) {
      const std::string t = trim(ls[i]);
      if (t.empty()) continue;
      if (t.rfind("```", 0) == 0) break;
      if (commas(t) == 0) break;  // prose after the table
      out += t + "\n";
    }
    return out;
  }
  // No header: the first block of lines with 4 commas.
  bool in = false;
  for (const auto& l : ls) {
    const std::string t = trim(l);
    if (commas(t) == 4 && t.rfind("```", 0) != 0) {
      out += t + "\n";
      in = true;
    } else if (in && !t.empty()) {
      break;
    }
  }
  return out;
}

std::once_flag g_curl_once;

std::size_t write_cb(char* p, std::size_t size, std::size_t n, void* ud) {
  static_cast<std::string*>(ud)->append(p, size * n);
  return size * n;
}

/// Replaces every occurrence of the secret (never log it).
std::string scrub(std::string s, const std::string& secret) {
  if (secret.size() < 4) return s;  // a too-short "key" cannot be told from text
  for (std::size_t p = s.find(secret); p != std::string::npos; p = s.find(secret, p)) s.replace(p, secret.size(), "***");
  return s;
}

std::string excerpt(const std::string& s, std::size_t n = 200) {
  std::string t = s.substr(0, n);
  for (char& c : t)
    if (c == '\n' || c == '\r') c = ' ';
  return s.size() > n ? t + "..." : t;
}

struct ProblemList {
  std::vector<std::pair<long, std::string>> items;
};
void collect(void* ctx, long line, const char* msg) { static_cast<ProblemList*>(ctx)->items.push_back({line, msg}); }

std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string csv_name(const char* n) {
  const std::string s = n;
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string url_host(const std::string& url) {
  std::size_t p = url.find("://");
  p = p == std::string::npos ? 0 : p + 3;
  std::size_t e = url.find_first_of("/?#", p);
  std::string auth = url.substr(p, e == std::string::npos ? std::string::npos : e - p);
  const std::size_t at = auth.rfind('@');
  if (at != std::string::npos) auth = auth.substr(at + 1);
  return auth;
}

std::string extract_csv(const std::string& answer) {
  const std::vector<std::string> ls = lines_of(answer);
  // Code fences: collect each fenced block.
  std::vector<std::vector<std::string>> fences;
  bool in = false;
  for (const auto& l : ls) {
    const std::string t = trim(l);
    if (t.rfind("```", 0) == 0) {
      if (!in) fences.emplace_back();
      in = !in;
      continue;
    }
    if (in) fences.back().push_back(l);
  }
  for (const auto& f : fences)
    for (const auto& l : f)
      if (is_header_line(l)) return csv_from_lines(f);
  if (!fences.empty()) {
    const std::string s = csv_from_lines(fences.front());
    if (!s.empty()) return s;
  }
  return csv_from_lines(ls);
}

HttpResult http_post_json(const std::string& url, const std::string& json_body, const std::string& bearer,
                          double timeout_s) {
  HttpResult r;
  std::call_once(g_curl_once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
  CURL* c = curl_easy_init();
  if (!c) {
    r.error = "cannot initialise libcurl";
    return r;
  }
  char errbuf[CURL_ERROR_SIZE] = {0};
  curl_slist* headers = nullptr;
  headers = curl_slist_append(headers, "Content-Type: application/json");
  headers = curl_slist_append(headers, "Expect:");  // no 100-continue round trip
  std::string auth;
  if (!bearer.empty()) {
    auth = "Authorization: Bearer " + bearer;
    headers = curl_slist_append(headers, auth.c_str());
  }
  const long timeout_ms = static_cast<long>(std::max(1.0, timeout_s * 1000.0));
  curl_easy_setopt(c, CURLOPT_URL, url.c_str());
  curl_easy_setopt(c, CURLOPT_POST, 1L);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, json_body.c_str());
  curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE, static_cast<long>(json_body.size()));
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, &write_cb);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &r.body);
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, timeout_ms);
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, std::min(timeout_ms, 15000L));
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_NOPROXY, "localhost,127.0.0.1,::1");
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);
  curl_easy_setopt(c, CURLOPT_USERAGENT, "objslam-priors/0.1");
  const CURLcode rc = curl_easy_perform(c);
  if (rc == CURLE_OK) {
    r.ok = true;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &r.status);
  } else {
    r.timed_out = rc == CURLE_OPERATION_TIMEDOUT;
    r.error = errbuf[0] ? errbuf : curl_easy_strerror(rc);
  }
  curl_slist_free_all(headers);
  curl_easy_cleanup(c);
  std::fill(auth.begin(), auth.end(), '\0');
  return r;
}

namespace {

/// The answer text of a chat-completion response; false with *why when the
/// request failed, the server answered an HTTP error, the JSON is not a chat
/// completion or the model refused.
bool answer_content(const HttpResult& h, const std::string& host, const std::string& tag, const GenerateOptions& opt,
                    std::string* content, std::string* why) {
  if (!h.ok) {
    if (h.timed_out)
      *why = tag + ": request to " + host + " timed out after " + format_number(opt.timeout_s) + " s";
    else
      *why = tag + ": request to " + host + " failed: " + h.error;
    return false;
  }
  nlohmann::json j = nlohmann::json::parse(h.body, nullptr, false);
  if (h.status < 200 || h.status >= 300) {
    std::string detail = excerpt(h.body);
    if (!j.is_discarded() && j.is_object() && j.contains("error")) {
      const auto& e = j["error"];
      if (e.is_object() && e.contains("message") && e["message"].is_string())
        detail = excerpt(e["message"].get<std::string>());
      else if (e.is_string())
        detail = excerpt(e.get<std::string>());
    }
    return *why = tag + ": " + host + " answered HTTP " + std::to_string(h.status) + ": " + detail, false;
  }
  if (j.is_discarded())
    return *why = tag + ": malformed JSON in the response from " + host + ": " + excerpt(h.body, 80), false;
  if (!j.is_object() || !j.contains("choices") || !j["choices"].is_array() || j["choices"].empty() ||
      !j["choices"][0].is_object() || !j["choices"][0].contains("message") ||
      !j["choices"][0]["message"].is_object())
    return *why = tag + ": unexpected JSON from " + host + ": no choices[0].message", false;
  const auto& msg = j["choices"][0]["message"];
  if (msg.contains("refusal") && msg["refusal"].is_string() && !msg["refusal"].get<std::string>().empty())
    return *why = tag + ": the model refused: " + excerpt(msg["refusal"].get<std::string>()), false;
  const auto& ch = j["choices"][0];
  if (ch.contains("finish_reason") && ch["finish_reason"].is_string() &&
      ch["finish_reason"].get<std::string>() == "content_filter")
    return *why = tag + ": the model refused (finish_reason content_filter)", false;
  if (!msg.contains("content") || !msg["content"].is_string())
    return *why = tag + ": unexpected JSON from " + host + ": choices[0].message.content is not a string", false;
  *content = msg["content"].get<std::string>();
  return true;
}

/// The rows of objects i0..i1 of the vocabulary from a validated table, in
/// the vocabulary's order; false with *why when one is missing.
bool batch_rows(const std::string& csv, const Vocabulary& voc, std::size_t i0, std::size_t i1, const std::string& tag,
                std::vector<std::string>& rows, std::string* why) {
  static PriorsTable t;
  t.parse_csv(csv.data(), csv.size(), nullptr, nullptr);
  for (std::size_t i = i0; i < i1; ++i) {
    const ClassPrior* p = nullptr;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (std::strcmp(t[k].name.c_str(), voc[i].c_str()) == 0) p = &t[k];
    if (!p) return *why = tag + ": internal error: validated table lacks '" + voc[i].c_str() + "'", false;
    rows[i] = csv_name(p->name.c_str()) + "," + format_number(p->length) + "," + format_number(p->width) + "," +
              format_number(p->height) + "," + std::to_string(p->orientation);
  }
  return true;
}

/// One batch of the vocabulary (objects i0..i1, names in bvocab) asked of the
/// model until its table validates, at most opt.retries times again with the
/// problems; false with *why.
bool generate_batch(const GenerateOptions& opt, const std::string& host, const Vocabulary& voc, std::size_t i0,
                    std::size_t i1, const std::string& bvocab, const std::string& tag, const std::string& prompt,
                    std::vector<std::string>& rows, GenerateResult& res, std::string* why) {
  nlohmann::json messages = nlohmann::json::array();
  messages.push_back({{"role", "user"}, {"content", prompt}});
  for (int attempt = 0; attempt <= opt.retries; ++attempt) {
    nlohmann::json req = {{"model", opt.model}, {"messages", messages}, {"temperature", opt.temperature}};
    ++res.requests;
    const HttpResult h = http_post_json(opt.endpoint, req.dump(), opt.api_key, opt.timeout_s);
    std::string content;
    if (!answer_content(h, host, tag, opt, &content, why)) return false;
    const std::string csv = extract_csv(content);
    ProblemList pl;
    if (csv.empty()) {
      pl.items.push_back({0, "no CSV table found in the answer"});
    } else {
      check_against_vocab(csv.data(), csv.size(), bvocab.data(), bvocab.size(), &collect, &pl);
    }
    if (pl.items.empty()) {
      if (!batch_rows(csv, voc, i0, i1, tag, rows, why)) return false;
      res.log.push_back(tag + ": " + std::to_string(i1 - i0) + " objects valid after " + std::to_string(attempt + 1) +
                        " request(s)");
      return true;
    }
    std::string problems;
    for (const auto& p : pl.items)
      problems += (p.first > 0 ? "line " + std::to_string(p.first) + ": " : std::string()) + p.second + "\n";
    res.log.push_back(scrub(tag + ": answer " + std::to_string(attempt + 1) + " invalid (" +
                                std::to_string(pl.items.size()) + " problem(s))",
                            opt.api_key));
    if (attempt == opt.retries) {
      *why = tag + ": the answer is still invalid after " + std::to_string(opt.retries) + " retr" +
             (opt.retries == 1 ? "y" : "ies") + ":\n" + problems;
      return false;
    }
    messages.push_back({{"role", "assistant"}, {"content", content}});
    messages.push_back({{"role", "user"},
                        {"content", "Your CSV has these problems (line numbers count from its header):\n" + problems +
                                        "Reply with the corrected complete CSV only, with the header "
                                        "object,length,width,height,orientation and exactly these " +
                                        std::to_string(i1 - i0) + " objects, names copied exactly:\n" + bvocab}});
  }
  return true;  // opt.retries < 0: nothing asked
}

}  // namespace

GenerateResult generate_priors(const std::string& vocab_text, const GenerateOptions& opt) {
  GenerateResult res;
  const std::string host = url_host(opt.endpoint);
  auto fail = [&](const std::string& m) {
    res.ok = false;
    res.error = scrub(m, opt.api_key);
    return res;
  };
  // Vocabulary (same parser as the validator).
  static Vocabulary voc;  // capacity-sized
  ProblemList vp;
  if (voc.parse(vocab_text.data(), vocab_text.size(), &collect, &vp) != Status::kOk) {
    std::string m = "vocabulary is invalid:";
    for (const auto& p : vp.items) m += "\n  line " + std::to_string(p.first) + ": " + p.second;
    return fail(m);
  }
  if (voc.size() == 0) return fail("vocabulary is empty");
  {
    std::vector<char> buf(vocab_text.size() + sizeof(kPriorsPrompt) + 16);
    const std::size_t n = build_prompt(vocab_text.data(), vocab_text.size(), buf.data(), buf.size());
    res.prompt_sha256 = sha256_hex(std::string(buf.data(), n));
  }
  if (opt.endpoint.empty()) return fail("no endpoint given (--endpoint URL)");
  const std::size_t batch = std::max<std::size_t>(1, opt.batch);
  const std::size_t nb = (voc.size() + batch - 1) / batch;
  res.batches = nb;
  std::vector<std::string> rows(voc.size());
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t i0 = b * batch, i1 = std::min(voc.size(), i0 + batch);
    std::string bvocab;
    for (std::size_t i = i0; i < i1; ++i) bvocab += std::string(voc[i].c_str()) + "\n";
    std::vector<char> pbuf(bvocab.size() + sizeof(kPriorsPrompt) + 16);
    const std::size_t pn = build_prompt(bvocab.data(), bvocab.size(), pbuf.data(), pbuf.size());
    if (pn == 0) return fail("cannot build the prompt");
    const std::string tag = "batch " + std::to_string(b + 1) + "/" + std::to_string(nb);
    std::string why;
    if (!generate_batch(opt, host, voc, i0, i1, bvocab, tag, std::string(pbuf.data(), pn), rows, res, &why))
      return fail(why);
  }
  res.table_csv = std::string(kPriorsHeader) + "\n";
  for (const auto& r : rows) res.table_csv += r + "\n";
  res.ok = true;
  return res;
}

}  // namespace objslam::sim
