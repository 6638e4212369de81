tiltd(8)

# NAME

tiltd - vehicle inclination from an accelerometer combo sensor, on D-Bus

# SYNOPSIS

*tiltd* [_OPTIONS_]

# DESCRIPTION

*tiltd* reads an ADXC150x-class combo sensor (accelerometer, gyroscope,
temperature) through libiio, applies the part's stored calibration and
temperature compensation, averages, and publishes pitch and roll with their
accuracy on the system bus as *org.tiltd.Tilt1*. It calibrates the part on
request (*org.tiltd.Tilt1.Calibration*), drives an optional slope-alarm GPIO
output and reads an optional level button.

The sensor is found by name, label or id among the IIO devices of the libiio
context (*local:* by default, or *ip:*_HOST_ through iiod). When it goes away
tiltd keeps running, reports *SensorState* "no-sensor", and picks the sensor
up again when it comes back.

A stored calibration is applied only to the part it was made on: its serial
number must match the sensor's. A calibration of another part is not applied,
*CalibrationState* says why and the file is kept.

# OPTIONS

Every option but *--config*, *--bus*, *--bus-address*, *--log* and *--verbose*
has the same-named key in *tiltd.conf*(5); the command line wins.

*--config* _FILE_
	Configuration file (INI). Default: _/etc/tiltd/tiltd.conf_. _/dev/null_
	runs on the defaults.

*--bus* *system*|*session*
	The bus to serve on (default: system).

*--bus-address* _ADDRESS_
	Serve on the bus at this D-Bus address instead (for tests).

*--log* *auto*|*journal*|*stderr*
	Where to log; *auto* logs to the journal when started by systemd.

*-v*, *--verbose*
	Log debug messages.

*--backend* *iio*|*dummy*|*replay*
	Where samples come from: a libiio device, a simulated ADXC1501, or a
	CSV capture.

*--uri* _URI_, *--device* _NAME_, *--sample-rate* _HZ_
	The libiio context, the device, and the output data rate to set.

*--replay-file* _FILE_, *--replay-paced* *yes*|*no*
	The capture of the replay backend, and whether to pace it at its rate.

*--dummy-seed* _N_, *--dummy-scenario* _SCENARIO_
	The simulated part and what happens to it (see *tiltd.conf*(5)).

*--publish-rate* _HZ_, *--deadband* _DEG_, *--averaging* _N_
	At most this many PropertiesChanged per second; republish angles that
	moved by more than the deadband; samples in the mean.

*--state-dir* _DIR_
	Where the calibration is stored (default: _/var/lib/tiltd_).

*--capture-timeout* _S_
	Seconds of motion before a calibration capture fails.

*--offset-tracking* *yes*|*no*
	In-service offset tracking (default: yes).

*--alarm-chip*, *--alarm-line*, *--alarm-angle*, *--alarm-hysteresis*, *--alarm-active-low*
	The slope alarm output (see *tiltd.conf*(5)).

*--button-chip*, *--button-line*, *--button-active-low*, *--button-samples*, *--button-debounce-ms*
	The level button input (see *tiltd.conf*(5)).

# SIGNALS

*SIGTERM*, *SIGINT*
	Stop cleanly (the alarm line is released).

*SIGHUP*
	Re-read the configuration and the stored calibration (*systemctl reload
	tiltd*). Sensor settings need a restart.

*SIGUSR1*, *SIGUSR2*
	With the dummy backend: turn the simulated part to its next *steps=*
	position, or move its temperature to the next *temps=* point.

# D-BUS INTERFACE

The object */org/tiltd/Tilt1* carries two interfaces; the introspection data
installed as _/usr/share/dbus-1/interfaces/org.tiltd.Tilt1.xml_ documents
every member.

*org.tiltd.Tilt1*
	Pitch, Roll, Accuracy (degrees), Temperature, YawRate, Stationary,
	CalibrationState, SampleRate, Averaging, SensorState, Timestamp, Sensor,
	SamplesDropped (samples missing from the sensor's stream);
	GetSnapshot returns them together. Anyone may read.

*org.tiltd.Tilt1.Calibration*
	Capture, CancelCapture, Compute, Inspect, Commit, Reset, Export, Import,
	ResetOffsetTracking; root and members of group *tilt* may call them. The
	properties OffsetTracking, OffsetCorrection, OffsetUncertainty,
	OffsetPeriods and OffsetPeriodsSeen show the in-service offset tracking.

Errors are named *org.tiltd.Error.*_Name_ (InvalidArgument, Busy, NoSensor,
NotStationary, NotEnoughCaptures, StoreFailed, AccessDenied, ...).

# FILES

_/etc/tiltd/tiltd.conf_
	The configuration, *tiltd.conf*(5).

_/var/lib/tiltd/calibration.json_
	The stored calibration, written atomically, bound to the part's serial.

_/var/lib/tiltd/offset_tracker.json_
	The in-service offset tracking's stationary periods, bound to the part
	and its calibration.

# EXIT STATUS

0 on a clean stop, 1 on a fatal error (bus name taken, bad configuration on
the command line), 2 on bad usage.

# SEE ALSO

*tiltctl*(1), *tiltd.conf*(5), *systemctl*(1), *busctl*(1)
