extends "../godot_runner/test_case.gd"
## One passing test and one failing assertion (line 10), for the supervisor's report.


func test_passes():
	assert_eq("a" + "b", "ab")


func test_fails():
	assert_eq(1 + 1, 3, "sum")
