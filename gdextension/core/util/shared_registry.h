// One object per key, shared by everything that uses it: made on first use, freed with its last
// user (one feature engine and one player clock per music source, one onnxruntime session and one
// model thread per model file). Taken when a user starts on something new, never per frame.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>

namespace cadenza::util {

// Look-ups so far through every registry, for the tests that a frame makes none.
int64_t shared_registry_lookups();
void count_shared_registry_lookup();

template <typename Key, typename T> class SharedRegistry {
public:
	// The object for `key` while anything holds it and `usable` accepts it, else what make() returns
	// (kept unless null; one found unusable stays with those holding it, and is no longer shared).
	template <typename Usable, typename Make> std::shared_ptr<T> get(const Key &key, Usable &&usable, Make &&make) {
		const std::lock_guard lock(mutex_);
		count_shared_registry_lookup();
		std::erase_if(objects_, [](const auto &entry) { return entry.second.expired(); });
		if (const auto found = objects_.find(key); found != objects_.end()) {
			if (auto existing = found->second.lock(); existing && usable(*existing)) {
				return existing;
			}
		}
		std::shared_ptr<T> made = make();
		if (made) {
			objects_[key] = made;
		}
		return made;
	}
	template <typename Make> std::shared_ptr<T> get(const Key &key, Make &&make) {
		return get(key, [](const T &) { return true; }, make);
	}

private:
	std::mutex mutex_;
	std::map<Key, std::weak_ptr<T>> objects_;
};

} // namespace cadenza::util
