// The live progress display: one line per running node on a terminal, plain lines otherwise.
#pragma once
#include <cstdio>
#include <memory>

#include "framework/run.h"

namespace mf {

/// A ProgressSink that draws to `out` (stderr): redrawn in place on a TTY, appended lines when not.
std::unique_ptr<ProgressSink> make_terminal_progress(std::FILE* out, bool tty);

}  // namespace mf
