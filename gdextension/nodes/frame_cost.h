// What Cadenza's own code costs a frame in allocations and locks taken, counted on the calling thread.
// Linux debug libraries wrap the library's calls to the C allocator and to pthread's locks at link
// time (SConstruct: frame_cost_wrapped), so everything linked into it is seen (the core, aubio,
// libc++'s operator new and std::mutex); Godot's own calls are not. Elsewhere nothing is counted.
#pragma once

#include <cstdint>

namespace cadenza {

struct FrameCost {
	int64_t allocations = 0;
	int64_t locks = 0; // mutex and read-write locks taken (tries too), condition waits
};

// Whether this library counts at all (frame_cost_totals() stays zero where it does not).
bool frame_cost_counted();

// What the modifiers' process and input calls have cost so far, over every thread.
FrameCost frame_cost_totals();

// Adds what its scope costs this thread to frame_cost_totals(). On the per-frame path: it allocates
// and locks nothing itself.
class FrameCostMeter {
public:
	FrameCostMeter();
	~FrameCostMeter();
	FrameCostMeter(const FrameCostMeter &) = delete;
	FrameCostMeter &operator=(const FrameCostMeter &) = delete;

private:
	FrameCost start_;
};

} // namespace cadenza
