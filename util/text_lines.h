// Line-oriented text files: the one loop every list reader shares.
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace sceneglue {

// Calls `on_line(line, number)` for each line of `path` that is neither blank
// nor a '#' comment (1-based numbers; a trailing '\r' removed). Throws Error
// naming the path (and `what`, e.g. "intrinsics list") when it cannot be opened.
void ForEachDataLine(const std::string& path, const std::string& what,
                     const std::function<void(const std::string& line, size_t number)>& on_line);

// Removes a UTF-8 byte-order mark from the start of a file's first line.
void StripByteOrderMark(std::string& first_line);

// The whole token as a finite number (std::stod accepts prefixes, "nan",
// "inf"); nullopt otherwise.
std::optional<double> ParseFiniteDouble(const std::string& token);

}  // namespace sceneglue
