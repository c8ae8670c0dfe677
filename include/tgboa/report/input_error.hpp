#pragma once
// The report module's one exception type: an input the caller handed over
// (an image, a plan file, an output path) cannot be used. what() is one line
// that starts with the file it is about. The CLI turns it into exit code 2.

#include <stdexcept>

namespace tgboa::report {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tgboa::report
