#pragma once
// NFF reader: the whole SPD grammar, read as a token stream (see docs/nff.md).
#include <stdexcept>
#include <string>

#include "scene/scene.h"

namespace transray::scene {

// A malformed scene: where (file:line:column) and what was expected.  what() is the
// complete one-line message "file:line:column: error: ...".
class NffError : public std::runtime_error {
 public:
  NffError(std::string file, int line, int column, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& message() const { return message_; }  // without the location

 private:
  std::string file_, message_;
  int line_, column_;
};

Scene read_nff_file(const std::string& path);                            // throws NffError
Scene read_nff_string(const std::string& text, const std::string& name);  // throws NffError

}  // namespace transray::scene
