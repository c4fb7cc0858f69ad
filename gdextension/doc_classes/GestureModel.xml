<?xml version="1.0" encoding="UTF-8" ?>
<class name="GestureModel" inherits="Resource" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		A learned gesture model: an [code].onnx[/code] file in Cadenza's model format, as a resource.
	</brief_description>
	<description>
		Godot loads [code].onnx[/code] files as [GestureModel] resources (through [ResourceFormatLoaderGestureModel]), so the FileSystem dock lists them, [member MusicGestureModifier3D.model] takes one by drag and drop or Quick Load, and an export carries the file with the scenes that use it, under any export filter. The shipped model is [code]res://addons/cadenza/models/default.onnx[/code].
		The resource holds the file's bytes as they were when it was loaded, checked against the format once; each modifier using it runs its own copy of the model's state, and all of them share one onnxruntime session and one worker thread. A file that is not a model Cadenza can run fails to load with [constant ERR_FILE_CORRUPT] and a line in the Output panel saying why.
		[codeblock]
		var modifier := MusicGestureModifier3D.new()
		modifier.model = load("res://addons/cadenza/models/default.onnx")
		print(modifier.model.model_name, ": ", modifier.model.channels)
		[/codeblock]
	</description>
	<tutorials>
		<link title="Quick start on an imported humanoid">https://github.com/cadenza-godot/cadenza/blob/main/README.md#quick-start-on-an-imported-humanoid</link>
		<link title="Ship your game">https://github.com/cadenza-godot/cadenza/blob/main/README.md#ship-your-game</link>
	</tutorials>
	<members>
		<member name="channels" type="PackedStringArray" setter="" getter="get_channels" default="PackedStringArray()">
			The music features the model listens to, in the order it takes them (feature schema names such as [code]rms[/code], [code]beat[/code] or [code]mfcc0[/code]). A model that needs audio features (MFCCs) learns nothing from MIDI input, which has none.
		</member>
		<member name="description" type="String" setter="" getter="get_description" default="&quot;&quot;">
			The model's own one-line description: its architecture, training data and where its model card is.
		</member>
		<member name="frame_rate" type="int" setter="" getter="get_frame_rate" default="0">
			Feature frames a second the model steps at (100 for the models Cadenza runs).
		</member>
		<member name="licence" type="String" setter="" getter="get_licence" default="&quot;&quot;">
			The licence the model's file states for itself.
		</member>
		<member name="model_name" type="String" setter="" getter="get_model_name" default="&quot;&quot;">
			The model's short name, as its file states it (for example [code]default-gru[/code]).
		</member>
	</members>
</class>
