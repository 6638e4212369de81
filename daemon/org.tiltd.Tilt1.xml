<!DOCTYPE node PUBLIC "-//freedesktop//DTD D-BUS Object Introspection 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/introspect.dtd">
<!-- SPDX-License-Identifier: MIT -->
<!--
  tiltd: inclination of a vehicle from an accelerometer/gyroscope combo sensor.
  Bus name org.tiltd.Tilt1, object /org/tiltd/Tilt1.
  Angles in degrees, temperature in °C, rates in °/s, time in µs (CLOCK_REALTIME).
  A reading that is not available is NaN (no sensor yet, not enough samples).
-->
<node name="/org/tiltd/Tilt1">
  <interface name="org.tiltd.Tilt1">
    <!-- Vehicle pitch (nose up positive) and roll (right side down positive), after
         calibration, temperature compensation, averaging and the mount matrix. -->
    <property name="Pitch" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="Roll" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Live accuracy of Pitch and Roll, ± degrees: a 99 % coverage bound — each
         of Pitch and Roll lies within ±Accuracy of the true angle with a
         probability of at least 99 %. Built for this reading from the
         calibration (its steps, fit residual and temperature points), the noise
         measured now and the samples averaged, the distance of the temperature
         from the calibration temperatures (the full drift when either
         temperature is unknown), the in-service offset tracking, and whether the
         calibration is verified to be this part's: each term an independent
         error (a spec limit ±L with nothing known inside it uniform, a
         measured term Gaussian), carried through the inclination geometry, and
         the bound their sum's own 99 % quantile (numerical convolution; never
         above the arithmetic sum of the limits). 90 when the geometry is
         saturated. Not a worst case: 1 reading in 100 may lie outside it. -->
    <property name="Accuracy" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="Temperature" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="YawRate" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- True while the averaged window holds no sample taken in motion. -->
    <property name="Stationary" type="b" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- "uncalibrated" or the steps applied, joined by '+': zero, flip,
         temp-offset, temp-gain, six-position, linearity. Or "refused: <why>":
         a stored calibration exists but is not applied (Pitch, Roll and
         Accuracy are an uncalibrated part's; the file is kept, and moved aside
         to calibration.json.refused[.N] by the next Commit), because it is
         damaged ("refused: <file>: checksum mismatch …") or of another part:
         "refused: calibration is for serial 'A', this part is 'B'", "… this part
         has no serial to check it against", "refused: calibration was made on
         an unidentified part (no serial), this part is 'B': calibrate this
         part", "refused: calibration is for model 'X', this part is 'Y'", or
         "refused: calibration is of a 2-axis part, this part has 3 axes". A
         calibration made on a part without a serial, on a part without a
         serial, is applied: the journal warns that the part cannot be
         verified. -->
    <property name="CalibrationState" type="s" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Sensor output data rate (Hz). -->
    <property name="SampleRate" type="d" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Samples in the current mean. -->
    <property name="Averaging" type="u" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- "running", "no-sensor" or "fault". -->
    <property name="SensorState" type="s" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Time of the newest sample in the published reading (µs, CLOCK_REALTIME). -->
    <property name="Timestamp" type="t" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- The sensor in use: model, serial, backend description. -->
    <property name="Sensor" type="s" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Samples missing from the sensor's stream since it started (tiltd's
         start, or the sensor's return after a loss): each gap between two
         consecutive samples' timestamps beyond 1.5 sample periods counts the
         periods it skipped (a kernel buffer that overflowed because tiltd did
         not read in time, a lost burst). 0 while nothing is lost; a source
         without timestamps or without a rate counts nothing. Announced only
         together with a reading that is announced, never alone. -->
    <property name="SamplesDropped" type="t" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- One consistent snapshot of every reading above, taken at one instant.
         Keys: Pitch, Roll, Accuracy, Temperature, YawRate, Stationary,
         CalibrationState, SampleRate, Averaging, SensorState, Timestamp, Sensor,
         SamplesDropped. -->
    <method name="GetSnapshot">
      <arg name="snapshot" type="a{sv}" direction="out"/>
    </method>
    <!-- Measure until accurate: wait for one reading whose Accuracy is at most
         accuracy_deg and return it. While the part is at rest tiltd averages
         longer and longer (a mean of its own beside the published one, up to
         timeout_s × SampleRate samples, at most 100000; motion restarts it, as
         it does the published mean), so the noise part of Accuracy falls until
         the bound is met; a reading is judged from 100 samples on. Asynchronous:
         any number of callers (up to 16 at once) wait side by side, the loop
         never blocks; a caller that leaves the bus is forgotten.
         accuracy_deg: > 0 and <= 90. timeout_s: 1..3600.
         Errors: org.tiltd.Error.InvalidArgument (names the argument);
         .AccuracyUnreachable (the bound is below what this part can reach at
         rest even with the longest mean: the message says what it can reach,
         e.g. "±0.001° is below what this part can reach here: ±4.123° at best");
         .NotStationary (the part kept moving for the capture timeout, 10 s by
         default, or never stood still for 100 samples before the timeout);
         .MeasureTimedOut (at rest, the bound was not reached in time: the best
         reached is named); .NoSensor (no sensor, or it went away meanwhile);
         .Busy (16 measurements waiting); .Cancelled (tiltd is stopping). -->
    <method name="Measure">
      <arg name="accuracy_deg" type="d" direction="in"/>
      <arg name="timeout_s" type="u" direction="in"/>
      <!-- The reading: degrees, ± degrees (its Accuracy, <= accuracy_deg), °C,
           and the number of samples in its mean. -->
      <arg name="pitch" type="d" direction="out"/>
      <arg name="roll" type="d" direction="out"/>
      <arg name="accuracy" type="d" direction="out"/>
      <arg name="temperature" type="d" direction="out"/>
      <arg name="samples" type="u" direction="out"/>
    </method>
    <!-- While a Measure waits, about 4 times a second, sent to its caller only
         (a unicast signal): the Accuracy of its mean now (NaN before there is
         one), the bound asked for, the samples in the mean, and whether the
         part is at rest. -->
    <signal name="MeasureProgress">
      <arg name="accuracy" type="d"/>
      <arg name="target" type="d"/>
      <arg name="samples" type="u"/>
      <arg name="stationary" type="b"/>
    </signal>
  </interface>

  <!-- Privileged (root and group tilt): calibration on the bench or in a chamber.
       Errors: org.tiltd.Error.InvalidArgument, .Busy, .NoSensor, .NotStationary,
       .ImplausibleCapture, .Cancelled, .NotEnoughCaptures, .InvalidCalibration,
       .NothingPending,
       .StoreFailed, .AccessDenied (caller not root, not the daemon's user,
       not in group tilt). -->
  <interface name="org.tiltd.Tilt1.Calibration">
    <!-- Average `samples` stationary samples with the part in `position` and keep
         the capture; the temperature is recorded from the sensor. Replies when the
         capture is complete; CaptureProgress is emitted on the way. A capture is
         restarted when the part moves, and fails with NotStationary after 10 s
         of motion. A capture whose mean is farther from the position's expected
         reading than a part within its specification can be (offset, drift,
         gain, nonlinearity, cross-axis and the noise of the mean, per axis) is
         not kept: ImplausibleCapture, naming the axis, what it read and by how
         many mg it is off. Compute names such a capture (an imported one) the
         same way. The temperature counts as measured only when the sensor has
         one. position: level, +x, -x, +y, -y, +z, -z, or a linearity point:
         angle:DEG (alias pitch:DEG, about the y axis) or roll:DEG (about the x
         axis), DEG in -90..90. samples: 16..100000. -->
    <method name="Capture">
      <arg name="position" type="s" direction="in"/>
      <arg name="samples" type="u" direction="in"/>
      <!-- keys: Position, Samples, Temperature, AccelX, AccelY, AccelZ (g),
           NoiseRms (mg) -->
      <arg name="result" type="a{sv}" direction="out"/>
    </method>
    <method name="CancelCapture"/>
    <!-- Fit a calibration from the captures kept. method: auto (the best the
         captures allow), zero, flip, six-position. Temperature compensation is
         added when captures exist at two or three temperatures, linearity when
         angle captures exist. The result is pending until Commit. -->
    <method name="Compute">
      <arg name="method" type="s" direction="in"/>
      <arg name="calibration" type="s" direction="out"/>
    </method>
    <!-- The pending calibration (or the active one when none is pending), JSON. -->
    <method name="Inspect">
      <arg name="calibration" type="s" direction="out"/>
    </method>
    <!-- Write the pending calibration atomically to the store and apply it. -->
    <method name="Commit"/>
    <!-- Drop captures and the pending calibration; with `factory`, also delete
         the stored calibration and run uncalibrated. StoreFailed when the file
         cannot be deleted: then nothing is dropped. -->
    <method name="Reset">
      <arg name="factory" type="b" direction="in"/>
    </method>
    <!-- Forget the stationary periods the offset tracking has seen: no
         correction until new ones are seen; the empty state is saved first.
         InvalidArgument when tracking is off or idle; StoreFailed when the
         state cannot be saved, and then nothing is forgotten. -->
    <method name="ResetOffsetTracking"/>
    <!-- The active calibration as a store file (JSON). -->
    <method name="Export">
      <arg name="calibration" type="s" direction="out"/>
    </method>
    <!-- Validate a store file (checksum, version, part) and make it pending. -->
    <method name="Import">
      <arg name="calibration" type="s" direction="in"/>
    </method>
    <property name="Captures" type="a(sudd)" access="read">
      <!-- position, samples, temperature (°C), noise rms (mg) -->
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="Capturing" type="b" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="Pending" type="b" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- In-service offset tracking: parked, a 3-axis part sees only gravity, so
         |a| = 1 g over stationary periods in several orientations makes the offset
         that appeared after calibration observable (a fixed-radius sphere fit per
         temperature band). The correction is applied to the readings. Announced
         by PropertiesChanged when they change. -->
    <!-- "off" (configuration), "idle: uncalibrated", "not possible: 2-axis part",
         "tracking". -->
    <property name="OffsetTracking" type="s" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- The correction subtracted per axis (x, y, z), mg, at the current
         temperature; 0 on an axis the orientations seen do not make observable.
         Never beyond ±10 mg. -->
    <property name="OffsetCorrection" type="ad" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Its uncertainty per axis, mg, 3σ; the 10 mg limit on an untracked axis. -->
    <property name="OffsetUncertainty" type="ad" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <!-- Stationary periods the correction uses, and periods seen in all (kept in
         the state directory's offset_tracker.json, bound to the part and its
         calibration; a new calibration starts afresh). -->
    <property name="OffsetPeriods" type="t" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <property name="OffsetPeriodsSeen" type="t" access="read">
      <annotation name="org.freedesktop.DBus.Property.EmitsChangedSignal" value="true"/>
    </property>
    <signal name="CaptureProgress">
      <arg name="position" type="s"/>
      <arg name="done" type="u"/>
      <arg name="total" type="u"/>
    </signal>
  </interface>
</node>
