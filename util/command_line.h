// The command line of this process, recorded once by the executable's main()
// so outputs can say which command made them (reports, summaries).
#pragma once

#include <string>

namespace sceneglue {

// Shell-quoted where an argument needs it.
void SetCommandLine(int argc, const char* const* argv);
// Empty when SetCommandLine was never called (a library user).
std::string CommandLine();

}  // namespace sceneglue
