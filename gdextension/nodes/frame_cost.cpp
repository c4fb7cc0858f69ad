#include "nodes/frame_cost.h"

#include <atomic>
#include <cstddef>

#if defined(CADENZA_FRAME_COST_WRAPPED)
#include <pthread.h>
#endif

namespace cadenza {

namespace {

// Initial-exec: read without __tls_get_addr, which may itself allocate the first time a thread asks.
#if defined(CADENZA_FRAME_COST_WRAPPED)
__attribute__((tls_model("initial-exec")))
#endif
thread_local FrameCost this_thread;

std::atomic<int64_t> total_allocations{0};
std::atomic<int64_t> total_locks{0};

} // namespace

bool frame_cost_counted() {
#if defined(CADENZA_FRAME_COST_WRAPPED)
	return true;
#else
	return false;
#endif
}

FrameCost frame_cost_totals() {
	return {total_allocations.load(std::memory_order_relaxed), total_locks.load(std::memory_order_relaxed)};
}

FrameCostMeter::FrameCostMeter() : start_(this_thread) {}

FrameCostMeter::~FrameCostMeter() {
	total_allocations.fetch_add(this_thread.allocations - start_.allocations, std::memory_order_relaxed);
	total_locks.fetch_add(this_thread.locks - start_.locks, std::memory_order_relaxed);
}

} // namespace cadenza

#if defined(CADENZA_FRAME_COST_WRAPPED)
// The linker sends the library's calls to X to __wrap_X (-Wl,--wrap=X) and __real_X is the C
// library's own.
extern "C" {
void *__real_malloc(size_t);
void *__real_calloc(size_t, size_t);
void *__real_realloc(void *, size_t);
void *__real_aligned_alloc(size_t, size_t);
int __real_posix_memalign(void **, size_t, size_t);
int __real_pthread_mutex_lock(pthread_mutex_t *);
int __real_pthread_mutex_trylock(pthread_mutex_t *);
int __real_pthread_rwlock_rdlock(pthread_rwlock_t *);
int __real_pthread_rwlock_wrlock(pthread_rwlock_t *);
int __real_pthread_cond_wait(pthread_cond_t *, pthread_mutex_t *);
int __real_pthread_cond_timedwait(pthread_cond_t *, pthread_mutex_t *, const struct timespec *);

void *__wrap_malloc(size_t size) {
	++cadenza::this_thread.allocations;
	return __real_malloc(size);
}
void *__wrap_calloc(size_t count, size_t size) {
	++cadenza::this_thread.allocations;
	return __real_calloc(count, size);
}
void *__wrap_realloc(void *memory, size_t size) {
	++cadenza::this_thread.allocations;
	return __real_realloc(memory, size);
}
void *__wrap_aligned_alloc(size_t alignment, size_t size) {
	++cadenza::this_thread.allocations;
	return __real_aligned_alloc(alignment, size);
}
int __wrap_posix_memalign(void **memory, size_t alignment, size_t size) {
	++cadenza::this_thread.allocations;
	return __real_posix_memalign(memory, alignment, size);
}
int __wrap_pthread_mutex_lock(pthread_mutex_t *mutex) {
	++cadenza::this_thread.locks;
	return __real_pthread_mutex_lock(mutex);
}
int __wrap_pthread_mutex_trylock(pthread_mutex_t *mutex) {
	++cadenza::this_thread.locks;
	return __real_pthread_mutex_trylock(mutex);
}
int __wrap_pthread_rwlock_rdlock(pthread_rwlock_t *lock) {
	++cadenza::this_thread.locks;
	return __real_pthread_rwlock_rdlock(lock);
}
int __wrap_pthread_rwlock_wrlock(pthread_rwlock_t *lock) {
	++cadenza::this_thread.locks;
	return __real_pthread_rwlock_wrlock(lock);
}
int __wrap_pthread_cond_wait(pthread_cond_t *condition, pthread_mutex_t *mutex) {
	++cadenza::this_thread.locks;
	return __real_pthread_cond_wait(condition, mutex);
}
int __wrap_pthread_cond_timedwait(pthread_cond_t *condition, pthread_mutex_t *mutex, const struct timespec *until) {
	++cadenza::this_thread.locks;
	return __real_pthread_cond_timedwait(condition, mutex, until);
}
}
#endif
