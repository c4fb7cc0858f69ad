extends "../godot_runner/test_case.gd"
## Godot crashes in the second test; the third never runs.


func test_before_crash():
	assert_true(true)


func test_crashes():
	OS.crash("fixture_crash deliberately crashes Godot")


func test_after_crash():
	assert_true(true)
