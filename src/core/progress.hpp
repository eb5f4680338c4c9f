// Progress lines: a long stage reports what it has done as one line of text at a time; the
// command line prints them ("anyrig: ..."), the library never does.
#pragma once
#include <functional>
#include <string>

namespace anyrig {

using Progress = std::function<void(const std::string&)>;

}  // namespace anyrig
