#include "core/features/aubio_log.h"

#include <aubio/aubio.h>

#include <mutex>
#include <utility>

namespace cadenza::features {

namespace {

thread_local std::string errors;

void keep_error(sint_t, const char_t *message, void *) {
	std::string text(message);
	while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) {
		text.pop_back();
	}
	errors += (errors.empty() ? "" : "; ") + text;
}

void drop(sint_t, const char_t *, void *) {}

} // namespace

void route_aubio_log() {
	static std::once_flag once;
	std::call_once(once, [] {
		aubio_log_set_function(&drop, nullptr);
		aubio_log_set_level_function(AUBIO_LOG_ERR, &keep_error, nullptr);
	});
}

std::string take_aubio_errors() {
	return std::exchange(errors, std::string());
}

} // namespace cadenza::features
