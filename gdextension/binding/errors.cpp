#include "binding/errors.h"

#include "binding/interface.h"

#include <string>

namespace gd {

void report_error(std::string_view message, const char *function, const char *file, int line) {
	const std::string text(message);
	api::print_error(text.c_str(), function, file, line, true);
}

void report_warning(std::string_view message, const char *function, const char *file, int line) {
	const std::string text(message);
	api::print_warning(text.c_str(), function, file, line, true);
}

} // namespace gd
