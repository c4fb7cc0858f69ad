#include "cli/progress.h"

#include <cstdio>
#include <string>

namespace cadenza::cli {

namespace {

constexpr int percent_of_whole = 100;

} // namespace

void ProgressBar::show(double fraction) {
	const int percent = static_cast<int>(fraction * percent_of_whole);
	if (!enabled_ || percent == shown_) {
		return;
	}
	shown_ = percent;
	const int filled = percent * width / percent_of_whole;
	std::fprintf(stderr, "\r[%s%*s] %3d%%", std::string(static_cast<size_t>(filled), '#').c_str(), width - filled, "",
			percent);
	std::fflush(stderr);
}

void ProgressBar::done() {
	if (enabled_ && shown_ >= 0) {
		std::fputc('\n', stderr);
	}
}

} // namespace cadenza::cli
