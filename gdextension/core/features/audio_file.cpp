#include "core/features/audio_file.h"

#include "core/features/aubio_log.h"

#include <aubio/aubio.h>

#include <memory>

namespace cadenza::features {

bool analyse_audio_file(const std::string &path, int64_t frame_rate, DeltaMode delta,
		const std::function<void(const Frame &)> &on_frame, const std::function<void(double)> &progress,
		AudioFileSummary *summary, std::string *error) {
	route_aubio_log();
	take_aubio_errors();
	constexpr uint_t block = 4096;
	const std::unique_ptr<aubio_source_t, void (*)(aubio_source_t *)> source(
			new_aubio_source(path.c_str(), 0, block), &del_aubio_source);
	if (!source) {
		const std::string why = take_aubio_errors();
		*error = "cannot read audio from '" + path + "'" + (why.empty() ? "" : ": " + why);
		return false;
	}
	const int64_t sample_rate = aubio_source_get_samplerate(source.get());
	const int64_t duration = aubio_source_get_duration(source.get());
	std::string why;
	auto analyzer = AudioAnalyzer::create({sample_rate, frame_rate, delta}, &why);
	if (!analyzer) {
		*error = "'" + path + "': " + why;
		return false;
	}
	const std::unique_ptr<fvec_t, void (*)(fvec_t *)> buffer(new_fvec(block), &del_fvec);
	AudioFileSummary result;
	result.sample_rate = sample_rate;
	auto count = [&](const Frame &frame) {
		++result.frames;
		on_frame(frame);
	};
	uint_t read = block;
	while (read == block) {
		aubio_source_do(source.get(), buffer.get(), &read);
		analyzer->push(buffer->data, read, 1, count);
		result.samples += read;
		if (duration > 0) {
			progress(std::min(1.0, static_cast<double>(result.samples) / static_cast<double>(duration)));
		}
	}
	analyzer->flush(count);
	result.sanitized_samples = analyzer->sanitized_samples();
	result.window_seconds = analyzer->window_seconds();
	if (summary) {
		*summary = result;
	}
	if (result.samples == 0) {
		const std::string reason = take_aubio_errors();
		*error = "'" + path + "' holds no audio" + (reason.empty() ? "" : ": " + reason);
		return false;
	}
	return true;
}

} // namespace cadenza::features
