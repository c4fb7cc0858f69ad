// Errors and warnings through Godot's own reporting, so they reach the Output panel and stderr with
// the C++ function, file and line they come from.
#pragma once

#include <string_view>

namespace gd {

void report_error(std::string_view message, const char *function, const char *file, int line);
void report_warning(std::string_view message, const char *function, const char *file, int line);

} // namespace gd

#define GD_ERROR(message) ::gd::report_error((message), __func__, __FILE__, __LINE__)
#define GD_WARNING(message) ::gd::report_warning((message), __func__, __FILE__, __LINE__)
