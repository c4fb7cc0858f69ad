extends "../godot_runner/test_case.gd"
## Does not compile (line 7, an undeclared name): the supervisor must report the suite with Godot's
## error. (A syntax error would also break gdformat and gdlint on the whole tree.)


func test_never_runs():
	assert_eq(undeclared_name, 1)
