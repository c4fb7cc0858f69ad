// A progress bar on stderr, "[###############               ]  50%", redrawn in place whenever the
// whole percentage changes.
#pragma once

namespace cadenza::cli {

class ProgressBar {
public:
	// A bar that is not `enabled` draws nothing (quiet, or stderr is not a terminal).
	explicit ProgressBar(bool enabled) : enabled_(enabled) {}
	// Shows `fraction` (0..1) done.
	void show(double fraction);
	// Ends the bar's line, if it drew one.
	void done();

private:
	static constexpr int width = 30; // characters between the brackets
	bool enabled_;
	int shown_ = -1; // the percentage drawn last, -1 for none
};

} // namespace cadenza::cli
