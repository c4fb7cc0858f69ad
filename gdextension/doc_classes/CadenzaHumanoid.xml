<?xml version="1.0" encoding="UTF-8" ?>
<class name="CadenzaHumanoid" inherits="Object" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Cadenza's canonical upper body: the 14 joints that gestures and models move.
	</brief_description>
	<description>
		The joints are named, and parented, as in [SkeletonProfileHumanoid]. Distances are in metres; the character faces +Z with its left side at +X, and every joint's rest rotation is identity. This class only has static methods.
	</description>
	<tutorials>
		<link title="Quick start on an imported humanoid">https://github.com/cadenza-godot/cadenza/blob/main/README.md#quick-start-on-an-imported-humanoid</link>
	</tutorials>
	<methods>
		<method name="build_skeleton" qualifiers="static">
			<return type="int" />
			<param index="0" name="skeleton" type="Skeleton3D" />
			<param index="1" name="height" type="float" default="1.75" />
			<description>
				Adds the canonical joints that [param skeleton] lacks, with their rest pose scaled to a body [param height] metres tall, and returns how many bones were added. Useful for tests and for building a mannequin.
			</description>
		</method>
		<method name="joint_names" qualifiers="static">
			<return type="PackedStringArray" />
			<description>
				Returns the 14 canonical joint names, parents before children.
			</description>
		</method>
	</methods>
</class>
