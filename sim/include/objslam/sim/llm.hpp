#pragma once
// LLM priors generation (paper §III-D) against an OpenAI-compatible
// chat-completions endpoint, and the `objslam priors` command.
//
//  - The prompt is objslam::sim::build_prompt() (the paper's text verbatim, a blank
//    line, one name per line). Large vocabularies are sent in batches of
//    --batch names (each batch its own conversation) so the model keeps the
//    names exact; the tables are joined in vocabulary order.
//  - Each answer: the CSV is extracted (code fences and prose tolerated) and
//    validated by objslam::sim::check_against_vocab() (priors_check.hpp). On problems the
//    model's answer and a user message listing every problem are appended to
//    the conversation and it is asked again, at most --retries times.
//  - Transport failures (timeout, connection refused, HTTP >= 400, malformed
//    JSON, refusal) are NOT retried: they end the command with a clear message
//    and exit code 1.
//  - The API key is read only from the environment variable named by
//    --api-key-env and sent as "Authorization: Bearer"; it never appears in
//    any message (messages are scrubbed of it) or file.
//  - The output is written atomically (temp file + rename, sim/io
//    atomic_file): a failed or partial generation never touches --out.
#include <cstdio>
#include <string>
#include <vector>

namespace objslam::sim {

/// SHA-256 of a byte string, lower-case hex (FIPS 180-4; own implementation).
std::string sha256_hex(const std::string& data);

/// The CSV inside a model's answer: the first ``` fence holding the header
/// line `object,...` (else the first fence), else the lines from the header
/// on; data lines are kept while they contain a comma (blank lines skipped),
/// so trailing prose is dropped. Without a header, the first block of lines
/// with 4 commas (the validator then reports the missing header). "" if none.
std::string extract_csv(const std::string& answer);

/// "host[:port]" of a URL, without user info (safe to log).
std::string url_host(const std::string& url);

struct HttpResult {
  bool ok = false;        ///< transport succeeded (any HTTP status)
  long status = 0;        ///< HTTP status
  std::string body;
  std::string error;      ///< transport error message when !ok
  bool timed_out = false;
};
/// POST application/json with libcurl (no proxy for localhost). bearer may be
/// empty (no Authorization header). timeout_s bounds the whole request.
HttpResult http_post_json(const std::string& url, const std::string& json_body, const std::string& bearer,
                          double timeout_s);

struct GenerateOptions {
  std::string endpoint;          ///< full URL of .../v1/chat/completions
  std::string model = "gpt-4o";  ///< "model" field of the request
  std::string api_key;           ///< value (already read from the environment); may be empty
  std::size_t batch = 40;        ///< names per request (>= 1)
  int retries = 2;               ///< re-asks per batch after a failed validation
  double timeout_s = 120;        ///< per request
  double temperature = 0;
};

struct GenerateResult {
  bool ok = false;
  std::string error;          ///< why it failed (scrubbed of the API key)
  std::string table_csv;      ///< validated table (header + rows in vocabulary order), no comments
  std::string prompt_sha256;  ///< of build_prompt(whole vocabulary), what `priors prompt` prints
  int requests = 0;           ///< HTTP requests made
  std::size_t batches = 0;
  std::vector<std::string> log;  ///< progress lines ("batch 1/3: ..."), scrubbed
};

/// Runs the whole generation for a vocabulary text (one name per line).
GenerateResult generate_priors(const std::string& vocab_text, const GenerateOptions& opt);

// The `objslam priors` command is apps/commands (objslam/apps/commands.hpp).

}  // namespace objslam::sim
