<?xml version="1.0" encoding="UTF-8" ?>
<class name="MusicGestureModifier3D" inherits="SkeletonModifier3D" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Moves a humanoid's upper body to music: head bobs, sways, lifts and breathing.
	</brief_description>
	<description>
		Add it as a child of a [Skeleton3D] whose bones use [SkeletonProfileHumanoid] names (Hips, Spine, Chest, UpperChest, Neck, Head, and the shoulders, arms and hands). It runs after any [AnimationPlayer] or [AnimationTree] on the same skeleton, so its gestures are added on top of the base animation, scaled by [member SkeletonModifier3D.influence].
		Even in silence the character breathes, so it is never frozen.
	</description>
	<tutorials>
	</tutorials>
	<methods>
		<method name="get_missing_bones" qualifiers="const">
			<return type="PackedStringArray" />
			<description>
				Returns the canonical joints (SkeletonProfileHumanoid names) the parent skeleton lacks. Gestures on those joints are skipped.
			</description>
		</method>
		<method name="reset">
			<return type="void" />
			<description>
				Returns to the start of the performance: gesture time restarts at zero and the skeleton's bones are looked up again.
			</description>
		</method>
	</methods>
	<members>
		<member name="bone_map" type="BoneMap" setter="set_bone_map" getter="get_bone_map">
			Maps the canonical joints (SkeletonProfileHumanoid names) to the skeleton's own bone names, for rigs named otherwise (Mixamo, Blender, ...). A joint the map leaves empty is looked up by its humanoid name.
		</member>
		<member name="breathing_depth" type="float" setter="set_breathing_depth" getter="get_breathing_depth" default="2.0">
			Peak chest lift of the breathing idle, in degrees. 0 turns breathing off.
		</member>
		<member name="breathing_rate" type="float" setter="set_breathing_rate" getter="get_breathing_rate" default="14.0">
			Breaths per minute of the breathing idle; about 14 for an adult at rest.
		</member>
		<member name="expressiveness" type="float" setter="set_expressiveness" getter="get_expressiveness" default="1.0">
			Global scale of every gesture: 0 is still, 1 as designed, 2 exaggerated.
		</member>
	</members>
	<signals>
		<signal name="skeleton_bound">
			<param index="0" name="mapped_bone_count" type="int" />
			<param index="1" name="missing_bones" type="PackedStringArray" />
			<description>
				Emitted when the modifier has looked up the canonical joints on its skeleton: at the first frame, and again when the skeleton or its bones change. [param missing_bones] names the joints it did not find.
			</description>
		</signal>
	</signals>
</class>
