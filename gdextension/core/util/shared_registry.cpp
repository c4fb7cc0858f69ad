#include "core/util/shared_registry.h"

#include <atomic>

namespace cadenza::util {

namespace {
std::atomic<int64_t> lookups{0};
} // namespace

int64_t shared_registry_lookups() {
	return lookups.load(std::memory_order_relaxed);
}

void count_shared_registry_lookup() {
	lookups.fetch_add(1, std::memory_order_relaxed);
}

} // namespace cadenza::util
