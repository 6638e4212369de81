tiltctl(1)

# NAME

tiltctl - inclination tools for ADXC150x-class sensors, and the client of tiltd

# SYNOPSIS

*tiltctl* [*--json*] _COMMAND_ [_OPTIONS_] [_ARGS_]

# DESCRIPTION

*tiltctl* works in two ways. Offline, on files, without a daemon: it
simulates captures of a part, computes a calibration from captures, replays a
capture through the same pipeline tiltd runs, and prints error budgets.
Online, it talks to *tiltd*(8) over D-Bus: it shows the reading, follows its
changes, and calibrates the part with prompts and progress.

Captures are CSV with units in the header
(*time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c*; a 2-axis part
leaves accel_z_g empty) and optional *# key=value* metadata lines (model,
serial, position). A capture without metadata is of an unidentified part.

# GLOBAL OPTIONS

*--json*
	Machine-readable JSON output, for every command.

*-h*, *--help*
	Help for tiltctl or for a command.

Online commands also take *--bus* *system*|*session* (default: system),
*--bus-address* _ADDRESS_ (e.g. unix:path=/run/x/bus) and *--bus-timeout* _S_
(default 10): the longest wait for the bus to accept the connection and for
each answer. A socket that never answers, a hung tiltd or an unreachable
*tcp:* address ends in exit status 3, the D-Bus error named.

# OFFLINE COMMANDS

*budget* [*--sensitivity-mg* _MG_] [*--offset-mg* _MG_] [*--nonlinearity-mg* _MG_] [*--offset-variation-mg* _MG_] [*--noise-rms-mg* _MG_] [*--averaging* _N_] [*--k* _K_ | *--runs* _M_ *--exceedances* _E_]
	The worst-case error budget: the article's Table 1, before and after
	calibration, and a custom column from the options.

*simulate* [*--model* *adxc1500*|*adxc1501*] [*--seed* _N_] (*--position* _P_ | *--pitch* _DEG_ *--roll* _DEG_) [*--temperature* _C_] [*--samples* _N_] [*--rate* _HZ_] [*--vibration* _G_] [*--ideal*] *-o* _FILE_
	Capture the simulated part to CSV. *--calibration-set* _DIR_ writes
	every capture a calibration needs (±1 g per axis at each of
	*--temperatures*, and *--angles*/*--roll-angles* for the linearity fit).

*calibrate* _FILE_... [*--method* *auto*|*zero*|*flip*|*six-position*] [*--position* _P_...] [*--model* _M_] [*--serial* _S_] [*--samples* _N_] *-o* _FILE_
	Compute a calibration from captures and write it atomically. Each file
	names its position in its metadata, or *--position* gives them in order.
	Captures of different parts are refused. The output must be a regular
	file or a new name.

*replay* _CAPTURE_ [*-c* _CALIBRATION_] [*--average* _N_] [*--mode* *running*|*block*] [*--every* _N_] [*--mount* _MATRIX_] [*--summary*] [*-o* _FILE_]
	Run a capture through the pipeline and write time, pitch, roll and
	accuracy as CSV. A calibration of another part is refused, with both
	serials named.

*report* _CALIBRATION_ [_CAPTURE_...] *-o* _FILE_ [*--average* _N_] [*--chart-js* _FILE_]
	Write a self-contained HTML report of a calibration: the part, the
	method, each axis's offset and gain over temperature (the fitted curve,
	and the flip pairs of the calibration captures given), the linearity
	residuals, the error budget, and, for captures of known angles
	(*# pitch_deg=*, *# roll_deg=*), a histogram of the replayed readings'
	errors beside the Accuracy they claimed. The plots are drawn by Chart.js,
	read from */usr/share/javascript/chart.js/chart.min.js* (Debian's
	libjs-chart.js) and inlined, so the file opens offline. A file that is
	not a valid calibration is refused with exit status 2.

# ONLINE COMMANDS

*status*
	Sensor, state, pitch and roll with their accuracy, temperature,
	calibration and rate.

*get* [_PROPERTY_...]
	Print properties (all, without names).

*watch* [*-n* _N_] [*-t* _S_]
	A line for every PropertiesChanged, until interrupted, _N_ changes or _S_
	seconds.

*measure* *--accuracy* _DEG_ [*--timeout* _S_]
	Wait for one reading whose Accuracy is at most _DEG_ (tiltd averages
	longer while the part stays at rest) and print pitch, roll, accuracy,
	temperature and the samples averaged; progress on stderr. Fails (exit 1)
	when _DEG_ is below what the part can reach (the message says what it
	can), when the part keeps moving, or after _S_ seconds (default 30).

*cal flip* _AXES_ | *cal zero* | *cal six-position* | *cal temperature* [*--finish*]
	Guided calibrations: tiltctl says how to turn the part, captures, and
	commits what tiltd computed.

*cal capture* _POSITION_ | *cal compute* | *cal commit* | *cal reset* | *cal inspect* | *cal cancel*
	The steps one by one.

*export* [_FILE_]
	Write tiltd's active calibration (JSON) to _FILE_ (atomically) or stdout.

*import* _FILE_ [*-y*] [*--no-commit*]
	Load a calibration into tiltd: validated, then committed after asking.

Calibration commands need root or membership of group *tilt*.

# EXIT STATUS

*0*
	Success.

*1*
	Failure (the operation failed; the message says why).

*2*
	Bad usage or an invalid argument.

*3*
	tiltd or the sensor is unavailable.

*4*
	Not permitted.

# EXAMPLES

Calibrate a simulated part and replay a capture with it:

```
tiltctl simulate --calibration-set cal/
tiltctl calibrate cal/*.csv -o calibration.json
tiltctl simulate --pitch 5 -o five.csv
tiltctl replay five.csv -c calibration.json --summary
tiltctl report calibration.json cal/*.csv five.csv -o report.html
```

Flip-calibrate the sensor tiltd runs:

```
tiltctl cal flip xyz
```

# SEE ALSO

*tiltd*(8), *tiltd.conf*(5)
