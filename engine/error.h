#pragma once
// Typed errors for bad user input. The CLI turns them into exit code 2.

#include <sstream>
#include <stdexcept>
#include <string>

namespace swarmex {

/// Bad input found while loading a scenario, study or map: names the file,
/// the line (0 when unknown) and the key, and says how to fix it.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& message)
      : std::runtime_error(format(file, line, key, message)),
        file_(std::move(file)),
        line_(line),
        key_(std::move(key)) {}

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] const std::string& key() const { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& message) {
    std::ostringstream what;
    what << (file.empty() ? "<input>" : file);
    if (line > 0) what << ':' << line;
    what << ": ";
    if (!key.empty()) what << "key '" << key << "': ";
    what << message;
    return what.str();
  }

  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace swarmex
