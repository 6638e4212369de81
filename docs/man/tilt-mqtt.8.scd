tilt-mqtt(8)

# NAME

tilt-mqtt - publish tiltd's inclination readings to an MQTT broker

# SYNOPSIS

*tilt-mqtt* [*--config*=_FILE_] [*--bus*=*system*|*session*] [*--bus-address*=_ADDRESS_] [*-v*]

# DESCRIPTION

*tilt-mqtt* subscribes to *tiltd*(8) on D-Bus (org.tiltd.Tilt1: its
PropertiesChanged signals, and GetSnapshot whenever tiltd appears) and publishes
the readings to an MQTT broker with libmosquitto. It needs no privilege on the
bus: tiltd's policy lets anyone read. It runs as its own sandboxed service,
*tilt-mqtt.service*, with a dynamic user.

A reading is published when Pitch, Roll or Accuracy moved by more than
*deadband* since the last one sent, the temperature by more than
*temperature_deadband* or the yaw rate by more than *yaw_rate_deadband*, or when SensorState, CalibrationState, Sensor or tiltd's presence
changed; at most *rate* readings a second (a change inside a period goes out at
the next slot). On every connection the bridge publishes *online* and then the
current reading, both retained.

If the connection is lost or cannot be made, the bridge tries again after
*reconnect_delay* seconds, then twice as long each time up to
*reconnect_delay_max*, and starts over once connected. A broker that refuses the
username or password ends the bridge with exit status 4; a refused TLS
certificate is logged with OpenSSL's reason and retried.

# TOPICS

_PREFIX_/reading
	One JSON object per reading (QoS and retain as configured):

```
{"pitch":5.0123,"roll":-2.9811,"accuracy":0.4102,"temperature":25.13,
 "yaw_rate":0.002,"stationary":true,"averaging":100,
 "time":"2026-12-15T18:09:13.123456Z","timestamp_us":1765822153123456,
 "sensor_state":"running","calibration":"zero","sensor":"adxc1501 ...",
 "units":{"pitch":"deg","roll":"deg","accuracy":"deg","temperature":"Cel",
          "yaw_rate":"deg/s"},"accuracy_confidence":0.99}
```

	Units are UCUM codes. *accuracy* is tiltd's Accuracy: each of pitch and
	roll is within it of the true angle with probability 0.99. Values tiltd
	has not got (no reading) are null; with tiltd off the bus *sensor_state*
	is *unavailable* and every reading value null.

_PREFIX_/status
	*online* (published on connection) or *offline* (published before a
	clean stop, and by the broker as the bridge's last will when it vanishes
	without disconnecting). Always retained.

# OPTIONS

*--config*=_FILE_
	The settings, *tilt-mqtt.conf* below. Default: /etc/tilt-mqtt/tilt-mqtt.conf;
	if that file is missing every default applies, any other missing file is
	an error.

*--bus*=*system*|*session*
	The bus tiltd is on. Default: system.

*--bus-address*=_ADDRESS_
	Read tiltd on the bus at this D-Bus address instead (tests).

*-v*, *--verbose*
	Log debug messages, libmosquitto's among them.

# CONFIGURATION

An INI file in the dialect of *tiltd.conf*(5). Every key is optional. Unlike
tiltd, any problem of the file (a bad value, an unknown section or key, a key
given twice) stops the bridge at start with exit status 2, naming the line and
the reason: a fallback could send the readings, or the password, unencrypted or
to another broker.

## [broker]

*host* = _NAME_, *port* = _N_
	The broker. Default: localhost, 1883.

*client_id* = _ID_
	Default: tilt-mqtt-_HOSTNAME_.

*keepalive* = _S_
	Seconds between keepalive pings; also how long a connection attempt may
	take. Default: 30.

*username* = _NAME_, *password_file* = _CREDENTIAL_|_PATH_
	Authentication; no username: none. The password is the first line of the
	file. A value without a slash names a systemd credential, read from
	*$CREDENTIALS_DIRECTORY* (a drop-in of the unit loads it, for example
	*LoadCredential=mqtt-password:/etc/tilt-mqtt/password*; see THE UNIT); with
	a slash it is a path.

*reconnect_delay* = _S_, *reconnect_delay_max* = _S_
	The backoff between connection attempts. Default: 1, 60.

## [tls]

*cafile* = _FILE_
	TLS is on when it is set: the broker's certificate must be signed by this
	CA and name the host.

*certfile* = _FILE_, *keyfile* = _CREDENTIAL_|_PATH_
	A client certificate and its key, both or neither. The key, like the
	password, may be a credential (for example
	*LoadCredential=mqtt-client-key:/etc/tilt-mqtt/client.key*).

## [publish]

*prefix* = _TOPIC_
	The topics' prefix, one per vehicle: UTF-8, no + or #, no leading or
	trailing slash. Default: tilt/_HOSTNAME_.

*qos* = *0*|*1*|*2*
	Default: 1.

*retain* = *yes*|*no*
	Keep the last reading on the broker for late subscribers. Default: yes.

*rate* = _HZ_
	At most this many readings a second. Default: 1.

*deadband* = _DEG_
	Default: 0.05.

*temperature_deadband* = _C_, *yaw_rate_deadband* = _DEG_PER_S_
	Default: 0.5, 1. Wider than tiltd's 0.05 on the bus: the gyro's noise
	alone moves the yaw rate by a few tenths of a degree a second.

# SIGNALS

*SIGTERM*, *SIGINT*
	Publish *offline* (retained), disconnect cleanly, exit 0.

# EXIT STATUS

*0* stopped by a signal; *1* failed (the bus connection closed, no bus); *2*
bad command line, settings, credentials or TLS files; *4* the broker refused
the username or password.

# THE UNIT

*tilt-mqtt.service* is installed disabled: name the broker in tilt-mqtt.conf,
then *systemctl enable --now tilt-mqtt*. It names no credentials (systemd 252
fails a unit whose *LoadCredential=* file is missing); a broker that needs a
password or a client key gets them from a drop-in, *systemctl edit tilt-mqtt*:

```
[Service]
LoadCredential=mqtt-password:/etc/tilt-mqtt/password
LoadCredential=mqtt-client-key:/etc/tilt-mqtt/client.key
```

# FILES

_/etc/tilt-mqtt/tilt-mqtt.conf_, _/etc/tilt-mqtt/password_,
_/etc/tilt-mqtt/client.key_, _/lib/systemd/system/tilt-mqtt.service_

# SEE ALSO

*tiltd*(8), *tiltctl*(1), *tiltd.conf*(5), *mosquitto_sub*(1), *systemd.exec*(5)
