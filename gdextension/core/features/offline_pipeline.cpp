// AudioAnalyzer::analyse_offline(): the feature engine on two threads for offline analysis.
//
// The reading thread runs what consume() does before a hop's analysis (the input stage) and the
// pitch tracker, which needs nothing but the hop's samples; the calling thread takes the samples
// through the same hop and frame boundaries as push() and gets each hop's pitch from the block
// that completed it. Both count analysis-rate samples from the same origin, so hops fall at the
// same samples on both sides and the frames are push()'s, bit for bit. Each unit is used by one
// thread only: the input stage and the pitch tracker by the reader, the rest by the caller.
//
// Before a block is added, the spectra of its hops and of its frames are made a batch at a time
// (AnalysisWindow::spectra_ahead()) and summed by the units that read them, each list in order, so
// every unit's state (the spectrum before, for the flux) follows its own series as in push().
#include "core/features/audio_analyzer.h"

#include "core/realtime/block_ring.h"

#include <algorithm>
#include <thread>
#include <utility>
#include <vector>

namespace cadenza::features {

namespace {

// An input block at the analysis rate, with the pitch of every hop completed in it, on its way
// from the reading thread to the analysing one.
struct AnalysedBlock {
	std::vector<float> samples; // `count` of them used
	int count = 0;
	int64_t input_end = 0;					  // input sample frames read up to the block's end
	std::vector<PitchYinFast::Pitch> pitches; // of each hop completed in the block, oldest first
	bool last = false;						  // the stream ends with it
};

std::vector<AnalysedBlock> ring_blocks(int blocks, int samples, int hops) {
	std::vector<AnalysedBlock> made(static_cast<size_t>(blocks));
	for (AnalysedBlock &block : made) {
		block.samples.resize(static_cast<size_t>(samples));
		block.pitches.reserve(static_cast<size_t>(hops));
	}
	return made;
}

} // namespace

void AudioAnalyzer::analyse_offline(
		int channels, const Reader &read, const std::function<void(const Frame &)> &on_frame) {
	const int stages = input_.halvings();
	const int hop = window_.hop();
	realtime::BlockRing<AnalysedBlock> ring(ring_blocks(16, offline_block, offline_block / hop + 1));
	std::thread reader([&, hop_fill = window_.hop_fill(), input_end = samples_]() mutable {
		std::vector<float> input(static_cast<size_t>(offline_block) * static_cast<size_t>(channels));
		// The pitch tracker's own copy of the hop in progress, started where push() left it.
		std::vector<float> pitch_hop(static_cast<size_t>(hop));
		std::copy_n(window_.hop_samples(), hop_fill, pitch_hop.data());
		for (bool last = false; !last;) {
			AnalysedBlock *block = ring.to_fill();
			if (!block) {
				return;
			}
			const int64_t got = std::max<int64_t>(0, read(input.data(), offline_block));
			last = got == 0;
			block->count = input_.process(input.data(), got, channels, block->samples.data());
			input_end += got;
			block->input_end = input_end;
			block->last = last;
			block->pitches.clear();
			const float *x = block->samples.data();
			int left = block->count;
			if (hop_fill > 0) { // the hop in progress first
				const int n = std::min(left, hop - hop_fill);
				std::copy_n(x, n, pitch_hop.data() + hop_fill);
				hop_fill += n;
				x += n;
				left -= n;
				if (hop_fill == hop) {
					block->pitches.push_back(pitch_tracker_.push(pitch_hop.data()));
					hop_fill = 0;
				}
			}
			if (hop_fill == 0) {
				// The block's whole hops together, so that the tracker transforms them eight at a time.
				const int whole = left / hop;
				const size_t before = block->pitches.size();
				block->pitches.resize(before + static_cast<size_t>(whole));
				pitch_tracker_.push_hops(x, whole, block->pitches.data() + before);
				hop_fill = left - whole * hop;
				std::copy_n(x + whole * hop, hop_fill, pitch_hop.data());
			}
			ring.filled();
		}
	});
	// Frame k is due once the input holds its audio; its analysis-rate samples then end at
	// frame_end(k) >> stages, with every hop completed up to there analysed, as in push().
	auto frame_at = [&](int64_t input_end) {
		const int64_t end = frame_end(next_frame_);
		return end <= input_end && end >> stages == window_.analysed();
	};
	// The block's hops and frames, their spectra made a batch at a time before the block is added.
	const size_t most_hops = static_cast<size_t>(offline_block / hop + 2);
	const size_t most_frames = static_cast<size_t>(offline_block * settings_.frame_rate / settings_.sample_rate + 2);
	std::vector<int64_t> hop_ends, frame_ends;
	std::vector<HopSpectrum> hop_spectra(most_hops);
	std::vector<FrameSpectrum> frame_spectra(most_frames);
	hop_ends.reserve(most_hops);
	frame_ends.reserve(most_frames);
	try {
		for (bool last = false; !last;) {
			const AnalysedBlock &block = ring.to_take();
			last = block.last;
			const float *x = block.samples.data();
			spectra_due(block.count, block.input_end, hop_ends, frame_ends);
			window_.look_ahead(x, block.count);
			hop_spectra_ahead(hop_ends.data(), static_cast<int>(hop_ends.size()), hop_spectra.data());
			frame_spectra_ahead(frame_ends.data(), static_cast<int>(frame_ends.size()), frame_spectra.data());
			size_t pitch = 0, next_hop = 0, next_frame = 0;
			for (int left = block.count;;) {
				while (frame_at(block.input_end)) {
					compute_frame(frame_spectra[next_frame++]);
					while (const Frame *frame = pop_frame()) {
						on_frame(*frame);
					}
				}
				if (left == 0) {
					break;
				}
				const int n = static_cast<int>(std::min<int64_t>(
						{left, hop - window_.hop_fill(), (frame_end(next_frame_) >> stages) - window_.analysed()}));
				window_.add(x, n);
				x += n;
				left -= n;
				if (window_.hop_complete()) {
					analyse_hop(block.pitches[pitch++], hop_spectra[next_hop++]);
					window_.next_hop();
				}
			}
			window_.end_look_ahead();
			samples_ = block.input_end;
			ring.taken();
		}
	} catch (...) {
		window_.end_look_ahead();
		ring.abandon();
		reader.join();
		throw;
	}
	reader.join();
	flush(on_frame);
}

void AudioAnalyzer::spectra_due(
		int count, int64_t input_end, std::vector<int64_t> &hop_ends, std::vector<int64_t> &frame_ends) const {
	hop_ends.clear();
	frame_ends.clear();
	const int64_t from = window_.analysed(), to = from + count;
	for (int64_t end = from + (window_.hop() - window_.hop_fill()); end <= to; end += window_.hop()) {
		hop_ends.push_back(end);
	}
	for (int64_t k = next_frame_; frame_end(k) <= input_end; ++k) {
		const int64_t end = frame_end(k) >> input_.halvings();
		if (end > to) {
			break;
		}
		if (end >= from) {
			frame_ends.push_back(end);
		}
	}
}

void AudioAnalyzer::hop_spectra_ahead(const int64_t *ends, int n, HopSpectrum *out) {
	constexpr int batch = lanes::batch_width;
	for (int first = 0; first < n; first += batch) {
		const int count = std::min(batch, n - first);
		const lanes::Batch *spectra = window_.spectra_ahead(ends + first, count, nullptr);
		float hfc[batch], flux[batch];
		hop_shape_.hfc_and_flux(spectra, count, hfc, flux);
		for (int i = 0; i < count; ++i) {
			out[first + i] = {hfc[i], flux[i]};
		}
	}
}

void AudioAnalyzer::frame_spectra_ahead(const int64_t *ends, int n, FrameSpectrum *out) {
	constexpr int batch = lanes::batch_width;
	for (int first = 0; first < n; first += batch) {
		const int count = std::min(batch, n - first);
		double energies[batch];
		const lanes::Batch *spectra = window_.spectra_ahead(ends + first, count, energies);
		float cepstra[batch * mfcc_count], centroid_bins[batch], flux[batch];
		mfcc_.compute(spectra, count, cepstra);
		frame_shape_.centroid_and_flux(spectra, count, centroid_bins, flux);
		for (int i = 0; i < count; ++i) {
			FrameSpectrum &spectrum = out[first + i];
			std::copy_n(cepstra + i * mfcc_count, mfcc_count, spectrum.cepstrum);
			spectrum.centroid_bin = centroid_bins[i];
			spectrum.flux = flux[i];
			spectrum.energy = energies[i];
		}
	}
}

} // namespace cadenza::features
