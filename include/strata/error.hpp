#pragma once
// Error types. Each carries enough to tell the user what to change:
// ConfigError names the file, line and key; ClError names the OpenCL call and
// its status code; BuildError carries the compiler log.
#include <stdexcept>
#include <string>
#include <vector>

namespace strata {

// One problem found in a config. `line` is 0 when the parser gave no position.
struct ConfigIssue {
  std::string file;
  int line = 0;
  std::string key;     // dotted key path, e.g. "job[1].dims"; may be empty
  std::string reason;  // a plain sentence, ideally with the fix
  std::string str() const;
};

// Thrown when one or more configs are invalid; nothing has run.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);
  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

// An OpenCL call failed at run time.
class ClError : public std::runtime_error {
 public:
  ClError(std::string call, int code);
  int code() const { return code_; }

 private:
  int code_;
};

// A kernel failed to compile; `log` is the compiler output with positions
// that point into the config file where the integrand was written.
class BuildError : public std::runtime_error {
 public:
  BuildError(const std::string& what, std::string log)
      : std::runtime_error(what), log_(std::move(log)) {}
  const std::string& log() const { return log_; }

 private:
  std::string log_;
};

// The symbolic name of an OpenCL status code, e.g. "CL_OUT_OF_RESOURCES".
const char* cl_error_name(int code);

}  // namespace strata
