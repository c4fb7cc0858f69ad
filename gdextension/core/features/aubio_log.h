// aubio prints errors and warnings to stdout/stderr itself. Cadenza routes them here instead:
// warnings are dropped (Cadenza checks its own settings), errors are kept per thread so the caller
// can put them in its own message.
#pragma once

#include <string>

namespace cadenza::features {

void route_aubio_log();
// The errors aubio reported on this thread since the last call, joined; empty if none.
std::string take_aubio_errors();

} // namespace cadenza::features
