tiltd.conf(5)

# NAME

tiltd.conf - configuration of tiltd

# SYNOPSIS

_/etc/tiltd/tiltd.conf_

# DESCRIPTION

An INI file read by *tiltd*(8) at start and on *SIGHUP*. Every key is
optional; the installed file lists each with its default, commented out. A
bad value is logged and the default is used; an unknown section or key is
logged as a warning. The same setting on tiltd's command line wins over the
file. SIGHUP re-reads the output, calibration, alarm and button settings and
the stored calibration; the *[sensor]* settings need a restart.

# [sensor]

*backend* = *iio*|*dummy*|*replay*
	A libiio device, a simulated ADXC1501, or a CSV capture. Default: iio.

*uri* = _URI_
	libiio context: *local:*, *ip:*_HOST_, *usb:*_BUS.DEV.INTF_. Default: local:.

*device* = _NAME_
	IIO device name, label or id. Empty: the first device with buffered
	accel x and y channels.

*sample_rate* = _HZ_
	Output data rate written to sampling_frequency; 0 keeps the device's rate.
	Default: 1000.

*replay_file* = _FILE_, *replay_paced* = *yes*|*no*
	The replay backend's capture, and whether to pace it at its own rate.

*dummy_seed* = _N_
	Which simulated part (each seed is another part, with its own serial).

*dummy_scenario* = _KEY=VALUE,..._
	What the simulated part does: *demo*, *pitch=*_DEG_, *roll=*_DEG_,
	*gravity=*_X:Y:Z_, *temp=*_C_, *ramp=*_C_PER_MIN_, *vibration=*_G_@_HZ_,
	*axes=*2|3, *loss=*_S_, *duration=*_S_, *steps=*_P1/P2/..._ (level, +x, -x,
	+y, -y, +z, -z, angle:_DEG_; SIGUSR1 turns the part to the next),
	*temps=*_C1/C2/..._ (SIGUSR2 moves to the next).

# [output]

*publish_rate* = _HZ_
	At most this many PropertiesChanged per second. Default: 10.

*deadband* = _DEG_
	Pitch, Roll and Accuracy are republished only when they moved more than
	this. Default: 0.01.

*averaging* = _N_
	Samples in the mean. Default: 100.

# [calibration]

*state_dir* = _DIR_
	Where calibration.json lives. Default: _/var/lib/tiltd_.

*capture_timeout* = _S_
	A capture fails with NotStationary after this many seconds of motion.
	Default: 10.

*offset_tracking* = *yes*|*no*
	In-service offset tracking on a calibrated 3-axis part: the offset that
	appears after calibration, estimated from stationary periods in several
	orientations (|a| = 1 g) and subtracted. State in
	_offset_tracker.json_ in *state_dir*. Default: yes.

# [alarm]

A GPIO output asserted while |pitch| or |roll| exceeds *angle*, released
below *angle* - *hysteresis*. Off while chip, line or angle (0) is unset.

*chip* = _CHIP_
	GPIO chip: name, path, label or number.

*line* = _LINE_
	Line name or offset.

*angle* = _DEG_, *hysteresis* = _DEG_, *active_low* = *yes*|*no*
	Defaults: 0 (off), 0.5, no.

# [button]

A GPIO input: a press starts a level capture of *samples* samples; when it
succeeds, a zero calibration is computed from it and committed.

*chip* = _CHIP_, *line* = _LINE_, *active_low* = *yes*|*no*
	Default active_low: yes.

*samples* = _N_, *debounce_ms* = _MS_
	Defaults: 1000, 50.

# EXAMPLE

```
[sensor]
device = adxc1501
sample_rate = 1000

[alarm]
chip = gpiochip0
line = SLOPE_ALARM
angle = 12
```

# SEE ALSO

*tiltd*(8), *tiltctl*(1)
