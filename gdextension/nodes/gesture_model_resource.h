// GestureModel: a learned gesture model (models/FORMAT.md) as a Godot resource, so a scene refers to
// its .onnx file as it refers to a texture: the FileSystem dock lists it, the modifier's `model`
// slot takes it by drag and drop, and an export carries it with the scenes that use it (an .onnx
// file is no resource type Godot knows, so without this loader no export filter but an explicit
// "*.onnx" would include it).
//
// It holds the file's bytes as they were when loaded, checked once against the format; every
// modifier using it makes its own runtime model from them. ResourceFormatLoaderGestureModel reads
// .onnx files into it, reporting a broken file as Godot's own loaders do.
#pragma once

#include "binding/class_db.h"
#include "core/model/gesture_model.h"

#include <memory>
#include <string>

namespace cadenza {

class GestureModelResource : public gd::Extension<GestureModelResource, gd::Resource> {
public:
	static constexpr const char *class_name = "GestureModel";
	static void bind_members(gd::ClassBinder<GestureModelResource> &b);

	// The model in the file at `path` (res://, user:// or a system path), checked; null with why
	// in `error` when it cannot be read or breaks the format. Without onnxruntime the bytes are
	// kept unchecked, so a project without the runtime still opens and exports its scenes.
	static gd::Ref<GestureModelResource> read(const gd::String &path, std::string *error);

	// The file's bytes; empty for a GestureModel made with new() and never loaded.
	const std::string &bytes() const { return *bytes_; }

	gd::String get_model_name() const;
	gd::String get_description() const;
	gd::String get_licence() const;
	gd::PackedStringArray get_channels() const;
	int64_t get_frame_rate() const;

private:
	std::shared_ptr<const std::string> bytes_ = std::make_shared<const std::string>();
	model::ModelInfo info_; // empty until checked
};

// Loads .onnx files as GestureModel resources; registered with ResourceLoader while the extension
// is loaded.
class GestureModelLoader : public gd::Extension<GestureModelLoader, gd::ResourceFormatLoader> {
public:
	static constexpr const char *class_name = "ResourceFormatLoaderGestureModel";
	static void bind_members(gd::ClassBinder<GestureModelLoader> &b);

	// Makes the loader and adds it to ResourceLoader; remove() takes it away again.
	static void add();
	static void remove();

	gd::PackedStringArray _get_recognized_extensions() const;
	bool _handles_type(const gd::StringName &type) const;
	gd::String _get_resource_type(const gd::String &path) const;
	gd::Variant _load(
			const gd::String &path, const gd::String &original_path, bool use_sub_threads, int64_t cache_mode) const;
};

} // namespace cadenza
