// `objslam priors <prompt|check|generate|eval>` (see objslam/apps/commands.hpp, docs/PRIORS.md).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/llm.hpp"
#include "objslam/sim/llm_eval.hpp"
#include "objslam/sim/objects.hpp"
#include "objslam/sim/priors_check.hpp"

namespace objslam::apps {
namespace {

using namespace objslam::sim;


const char* kUsage =
    "usage: objslam priors prompt   --vocab FILE\n"
    "       objslam priors check    --vocab FILE ANSWER.csv\n"
    "       objslam priors generate --vocab FILE --endpoint URL [--model NAME] [--api-key-env VAR]\n"
    "                               [--batch N] [--retries N] [--timeout S] --out FILE\n"
    "       objslam priors eval     --priors FILE --gt OBJECTS.csv [--json OUT]\n"
    "  prompt    print the paper's prompt followed by the vocabulary (one name per line)\n"
    "  check     validate a priors CSV against the vocabulary (exit 0 valid, 1 invalid)\n"
    "  generate  ask an OpenAI-compatible chat-completions endpoint, validate, retry with the\n"
    "            problems, write the table atomically (defaults: --model gpt-4o --batch 40\n"
    "            --retries 2 --timeout 120; the API key is read from the variable --api-key-env)\n"
    "  eval      paper SIV-C metrics of a priors table against labelled boxes\n";

/// A sub-command's options (each --name VALUE) and its other arguments.
struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> opts;
  std::string bad;    ///< the parse error
  bool help = false;  ///< -h / --help
  const std::string* get(const std::string& k) const {
    for (const auto& o : opts)
      if (o.first == k) return &o.second;
    return nullptr;
  }
};

Args parse_args(int argc, char** argv, int from, const std::vector<std::string>& known) {
  Args a;
  cli::Parser p("objslam priors");
  for (const std::string& k : known)
    p.value(k, [&a, k](const std::string& v, std::string*) {
      a.opts.push_back({k, v});
      return true;
    });
  p.positionals(&a.positional);
  const cli::Parser::Result r = p.parse(argc, argv, from);
  a.help = r == cli::Parser::Result::kHelp;
  if (r == cli::Parser::Result::kError) a.bad = p.error();
  return a;
}

int usage(std::FILE* err, const std::string& why) {
  if (!why.empty()) std::fprintf(err, "objslam priors: %s\n", why.c_str());
  std::fputs(kUsage, err);
  return 2;
}

bool read_or_report(const std::string& path, std::string& text, std::FILE* err) {
  Diagnostics d;
  if (!read_text_file(path, text, d)) {
    d.print(err);
    return false;
  }
  return true;
}

bool parse_number_arg(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == 0 && std::isfinite(v);
}

int cmd_prompt(const Args& a, std::FILE* out, std::FILE* err) {
  const std::string* vf = a.get("--vocab");
  if (!vf || !a.positional.empty()) return usage(err, "prompt needs --vocab FILE");
  std::string v;
  if (!read_or_report(*vf, v, err)) return 1;
  Diagnostics d;
  FileReport ctx{&d, *vf};
  static Vocabulary voc;
  voc.parse(v.data(), v.size(), &report_error, &ctx);
  if (!d.ok() || voc.size() == 0) {
    if (voc.size() == 0) d.error(*vf, 0, "empty vocabulary");
    d.print(err);
    return 1;
  }
  std::vector<char> buf(v.size() + sizeof(kPriorsPrompt) + 16);
  const std::size_t n = build_prompt(v.data(), v.size(), buf.data(), buf.size());
  std::fwrite(buf.data(), 1, n, out);
  return n > 0 ? 0 : 1;
}

int cmd_check(const Args& a, std::FILE* out, std::FILE* err) {
  const std::string* vf = a.get("--vocab");
  if (!vf || a.positional.size() != 1) return usage(err, "check needs --vocab FILE and one ANSWER.csv");
  const std::string& af = a.positional[0];
  std::string v, t;
  if (!read_or_report(*vf, v, err) || !read_or_report(af, t, err)) return 1;
  Diagnostics d;
  FileReport ctx{&d, af};
  const Status st = check_against_vocab(t.data(), t.size(), v.data(), v.size(), &report_error, &ctx);
  if (st != Status::kOk || !d.ok()) {
    d.print(err);
    std::fprintf(err, "%s: %zu problem(s)\n", af.c_str(), d.errors());
    return 1;
  }
  static PriorsTable table;
  table.parse_csv(t.data(), t.size(), nullptr, nullptr);
  std::fprintf(out, "%s: ok (%zu objects)\n", af.c_str(), table.size());
  return 0;
}

int cmd_generate(const Args& a, std::FILE* out, std::FILE* err) {
  const std::string* vf = a.get("--vocab");
  const std::string* ep = a.get("--endpoint");
  const std::string* of = a.get("--out");
  if (!vf || !ep || !of || !a.positional.empty())
    return usage(err, "generate needs --vocab FILE --endpoint URL --out FILE");
  GenerateOptions o;
  o.endpoint = *ep;
  if (const auto* m = a.get("--model")) o.model = *m;
  double x;
  if (const auto* b = a.get("--batch")) {
    if (!parse_number_arg(*b, x) || x < 1 || x != std::floor(x)) return usage(err, "--batch must be an integer >= 1");
    o.batch = static_cast<std::size_t>(x);
  }
  if (const auto* r = a.get("--retries")) {
    if (!parse_number_arg(*r, x) || x < 0 || x > 20 || x != std::floor(x))
      return usage(err, "--retries must be an integer in 0..20");
    o.retries = static_cast<int>(x);
  }
  if (const auto* t = a.get("--timeout")) {
    if (!parse_number_arg(*t, x) || !(x > 0)) return usage(err, "--timeout must be a number of seconds > 0");
    o.timeout_s = x;
  }
  if (const auto* k = a.get("--api-key-env")) {
    const char* v = std::getenv(k->c_str());
    if (!v || !*v) {
      std::fprintf(err, "objslam priors: environment variable %s is not set or empty\n", k->c_str());
      return 1;
    }
    o.api_key = v;
  }
  std::string vocab;
  if (!read_or_report(*vf, vocab, err)) return 1;
  const GenerateResult r = generate_priors(vocab, o);
  for (const auto& l : r.log) std::fprintf(err, "objslam priors: %s\n", l.c_str());
  if (!r.ok) {
    std::fprintf(err, "objslam priors: generation failed, %s left untouched: %s\n", of->c_str(), r.error.c_str());
    return 1;
  }
  std::string content;
  content += "# model: " + o.model + "\n";
  content += "# endpoint host: " + url_host(o.endpoint) + "\n";
  content += "# date: " + io::utc_now("%Y-%m-%dT%H:%M:%SZ") + "\n";
  content += "# prompt sha256: " + r.prompt_sha256 + "\n";
  content += "# vocabulary: " + path_filename(*vf) + " (" + std::to_string(r.batches) + " batch(es) of up to " +
             std::to_string(o.batch) + " names, " + std::to_string(r.requests) + " request(s))\n";
  content += r.table_csv;
  // Final guard: what is written validates against the whole vocabulary.
  Diagnostics d;
  FileReport ctx{&d, *of};
  if (check_against_vocab(content.data(), content.size(), vocab.data(), vocab.size(), &report_error, &ctx) !=
      Status::kOk) {
    d.print(err);
    std::fprintf(err, "objslam priors: internal error: the joined table does not validate; %s left untouched\n",
                 of->c_str());
    return 1;
  }
  Diagnostics wd;
  if (!write_file_atomic(*of, content, wd)) {
    std::fprintf(err, "objslam priors: %s\n", wd.items().back().str().c_str());
    return 1;
  }
  std::fprintf(out, "%s: %zu objects written (model %s, %d request(s))\n", of->c_str(),
               static_cast<std::size_t>(std::count(r.table_csv.begin(), r.table_csv.end(), '\n') - 1),
               o.model.c_str(), r.requests);
  return 0;
}

int cmd_eval(const Args& a, std::FILE* out, std::FILE* err) {
  const std::string* pf = a.get("--priors");
  const std::string* gf = a.get("--gt");
  if (!pf || !gf || !a.positional.empty()) return usage(err, "eval needs --priors FILE --gt OBJECTS.csv");
  std::string t;
  if (!read_or_report(*pf, t, err)) return 1;
  Diagnostics d;
  FileReport ctx{&d, *pf};
  static PriorsTable table;
  if (table.parse_csv(t.data(), t.size(), &report_error, &ctx) != Status::kOk) {
    d.print(err);
    return 1;
  }
  std::vector<ObjectRow> gt;
  if (!read_objects_csv(*gf, gt, d) || !d.ok()) {
    d.print(err);
    if (!d.ok()) return 1;
  }
  PriorsEval e;
  const bool ok = evaluate_priors(table, gt, *gf, e, d);
  d.print(err);
  if (!ok) return 1;
  std::fprintf(out, "objects evaluated      %zu (without prior: %zu)\n", e.objects, e.unmatched);
  std::fprintf(out, "MRE of dimensions      %.4f\n", e.mre);
  std::fprintf(out, "volume exceeds prior   %.4f\n", e.volume_exceed_share);
  std::fprintf(out, "orientation strict     %.4f\n", e.orientation_strict);
  std::fprintf(out, "orientation weighted   %.4f\n", e.orientation_weighted);
  for (const auto& [label, c] : e.per_category) std::fprintf(out, "  %-24s n=%-4zu MRE %.4f\n", label.c_str(), c.n, c.mre);
  if (const auto* jf = a.get("--json")) {
    Diagnostics wd;
    if (!write_file_atomic(*jf, priors_eval_json(e), wd)) {
      std::fprintf(err, "objslam priors: %s\n", wd.items().back().str().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

int priors_command(int argc, char** argv, std::FILE* out, std::FILE* err) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? err : out);
    return argc < 2 ? 2 : 0;
  }
  const std::string sub = argv[1];
  using Cmd = int (*)(const Args&, std::FILE*, std::FILE*);
  struct Sub {
    const char* name;
    Cmd fn;
    std::vector<std::string> options;
  };
  static const Sub kSubs[] = {
      {"prompt", &cmd_prompt, {"--vocab"}},
      {"check", &cmd_check, {"--vocab"}},
      {"generate", &cmd_generate,
       {"--vocab", "--endpoint", "--model", "--api-key-env", "--batch", "--retries", "--timeout", "--out"}},
      {"eval", &cmd_eval, {"--priors", "--gt", "--json"}},
  };
  for (const Sub& s : kSubs) {
    if (sub != s.name) continue;
    const Args a = parse_args(argc, argv, 2, s.options);
    if (a.help) return std::fputs(kUsage, out), 0;
    return a.bad.empty() ? s.fn(a, out, err) : usage(err, a.bad);
  }
  return usage(err, "unknown sub-command '" + sub + "'");
}

}  // namespace objslam::apps
