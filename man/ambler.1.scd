ambler(1)

# NAME

ambler - make servo puppets of four-legged animals walk, trot and run

# SYNOPSIS

*ambler* _COMMAND_ [_OPTIONS_]...

*ambler* *help* [_COMMAND_]

*ambler* *--version*

# DESCRIPTION

ambler plays a perception-based procedural gait model on a servo puppet of
a quadruped. A library of Fourier-series models of joint rotations, one per
gait (walk, trot, run) and trait (light, heavy, young, old), is blended by
gait type, weight, age and speed into a continuous, cyclic pose of all four
legs. The pose is mapped through each servo's calibration table and safety
limits and sent as one sync write per cycle to a Dynamixel (Protocol 2.0 or
1.0) or Feetech (SCS/STS) servo bus, or to the built-in simulated servo
chain, which speaks the same bytes.

# OPTIONS

*-h*, *--help*
	With a command: describe it and its options (*ambler help* _COMMAND_
	says the same). Alone: list the commands. Every command takes it.

*--version*
	Print the version, and whether the ROS 2 bridge was built in
	(*ambler --version*).

# COMMANDS

## ambler run

*ambler run* _PUPPET_ [_OPTIONS_] [_gait parameters_]

Play the gait on the puppet's servos (*ambler-puppet*(5)): every cycle the
pose is mapped through each servo's calibration table, clamped and
rate-limited, and sent as one sync write; present positions are read back.
The run starts softly from where the servos are and ends softly at the rest
pose. Ctrl-C stops softly; a second Ctrl-C switches torque off at once.

Before torque goes on, each servo gets the puppet's setup values (EEPROM read
first and written only when different, torque off, read back; each write a
*setup* event of the recording and each EEPROM write told on standard
error) and, with bus.watchdog\_ms, its Bus Watchdog armed; the watchdog is
cleared when the loop ends. A warning names the servo whose return delay
makes the cycle too long for the rate, and the rate that fits.

*--bus* sim|_PORT_
	The in-process simulated device of the puppet's drive (the servo chain,
	or a simulated Maestro), or a serial port: a path or a USB identity (see
	PORT NAMES; a Maestro also takes usb-maestro[:_SERIAL_]); default: the
	puppet file's bus.port.

*--preset* _NAME_
	Start from a preset of the puppet file (default: its default\_preset).
	Options on the command line override it.

*--duration* _S_
	Gait time before the soft stop (default 10; 0: until stopped).

*--rate* _HZ_
	Control rate (default: the puppet's rate\_hz).

*--read-every* _N_
	Read present positions every _N_-th cycle.

*--record* _FILE_
	Write the recording (CSV, one row per cycle) and its events to
	_FILE_.events.csv, for *ambler check*.

*--sim-start* mid|rest|scatter
	Simulated servos start mid-range, at rest, or where a hand left them
	(scatter, the default).

*--sim-fault* _SPEC_
	Inject a simulator fault (e.g. 5:noreply@3s); repeatable. _SPEC_ is
	that of *ambler sim --fault*, or for a Maestro or Modbus RTU drives
	that of *ambler sim --drive* (Maestro: noreply, late=_DUR_,
	error[=_BITS_], reset; modbus-rtu: _UNIT_:noreply, crc, exception=_CODE_,
	slow=_DELAY_, alarm=_BITS_).

*--sim-gpio* _SPEC_
	A change of the simulated GPIO lines of the puppet file's gpio section
	(simulated bus only); repeatable. _SPEC_ is _ROLE_:_ACTION_@_TIME_:
	estop:trip@3.2s, estop:release@5s, start:press@6s; actions trip,
	release, on, off, press[=_HOLD_], glitch[=_WIDTH_] (shorter than the
	debounce), bouncy-press[=_HOLD_]; _TIME_ in seconds of the run (3.2,
	3.2s, 3200ms). See docs/gpio.md.

*--sim-echo*
	The simulated chain echoes every byte sent before any reply, as a
	half-duplex adapter without echo cancelling does (*ambler sim --echo*
	in process), so a run can be tried both ways.

*--echo* auto|on|off
	Whether the adapter echoes what it sends; overrides the puppet file's
	bus.echo (default auto: the first frame tells). When the bus echoes,
	the run says so once.

*--no-realtime*
	Run the cycles back to back (simulated bus only); the times recorded
	are the scheduled ones. For tests and previews.

*--priority* _N_
	Real-time priority (SCHED\_FIFO) of the loop, when allowed (default 50;
	0: an ordinary process).

*--ros2*
	Join the ROS 2 graph over DDS (Cyclone DDS, no ROS installation
	needed): publish /joint_states, /ambler/joint\_goals and /diagnostics,
	and take gait parameters from /ambler/gait, /ambler/weight, /ambler/age,
	/ambler/speed\_multiplier and /ambler/preset, checked and ramped as the
	keys are. Also on with a ros2 section in the puppet file
	(*ambler-puppet*(5)); the domain id is the file's, else ROS\_DOMAIN\_ID,
	else 0. A usage error when ambler was built without Cyclone DDS
	(*ambler --version* says whether it was).

*--show* _NAME_
	Play a show of the puppet file: its steps, loops, idle preset and
	schedule (*ambler-puppet*(5), docs/shows.md). The status line names the
	show, the step and the time to the next. The run lasts until stopped,
	or until the show ends when it has no idle preset (*--duration* still
	bounds it). Not with *--change*.

*--start-at* _TIME_
	With *--show*: the show's time 0 is _TIME_, an ISO 8601 date and time
	with its zone (2026-05-01T10:00:00Z, 2026-05-01T12:00:00+02:00). The
	show's timeline is then a function of the system clock: puppets whose
	clocks are synchronised (NTP, PTP) play it in step, and one started late
	catches up smoothly and joins in phase. Before _TIME_ the puppet stands
	in the show's first pose. For a show with a schedule, the show's time 0
	is the opening of the window open at _TIME_ (or at the start, _TIME_
	being past), else of the next one: puppets started at different times
	in a window play in phase (docs/shows.md).

*--sim-clock* _TIME_
	With *--no-realtime*: the wall clock at the run's start (ISO 8601, as
	*--start-at*), for schedules and *--start-at* in tests and previews.

*--status-file* _PATH_
	Keep the run's status in _PATH_ for *ambler status* (about once a
	second, replaced whole). Default: in $RUNTIME\_DIRECTORY (the service
	ambler@horse: /run/ambler/horse), else $XDG\_RUNTIME\_DIR/ambler, named
	after the puppet file.
*--osc* _PORT_
	Take show control over OSC on UDP _PORT_ (0: a free one, named in the
	log): /ambler/show, /ambler/preset, /ambler/gait, /ambler/weight,
	/ambler/age, /ambler/speed, /ambler/stop (the show to its idle preset;
	the run goes on), /ambler/start, /ambler/next and /ambler/status (a
	reply with the state), every value checked and ramped as the keys'
	are (docs/osc.md). From loopback only unless the puppet file's osc
	section allows other sources; everything refused is counted and is an
	event of the recording. Also on with an osc section in the puppet file.
	A usage error when ambler was built without liblo (*ambler --version*
	says whether it was).

*--quiet*
	No status line or log.

Under systemd (a unit of Type=notify, such as the installed
*ambler@.service*): READY=1 once the servos answered, torque is on and the
first cycle has run; WATCHDOG=1 every quarter of WATCHDOG\_USEC, but only
while the loop keeps at least half of its rate (a stuck or badly late loop
is restarted); STATUS= with the show, its step, the state and the faults;
RELOADING=1 and READY=1 around a reload; STOPPING=1 at the soft stop. When
standard error is the journal (JOURNAL\_STREAM), every line starts with its
syslog priority (<3> errors and faults, <4> warnings, <6> information) and
the status line is printed once a minute.

A port that goes away mid-run (the adapter unplugged) is a fault, reported
in the cycle it happens and handed to the fault policy; with
bus.reconnect: true (*ambler-puppet*(5)) the run looks for the adapter
again by its name or USB identity and resumes with a soft start from the
present pose. With a recover section (*ambler-puppet*(5)) any fault is
retried that way: the run waits with back-off, probes every servo, sets them
up again and resumes once all answer, or gives up after its tries. The exit
status is 4 after a fault the run did not recover from (or gave up on), 0
when it recovered from every fault; the summary line counts the recovered
faults.

Keys on a terminal: *w* *t* *r* walk, trot, run (with the speed of the
puppet's preset of that name, if it has one); *h* *l* heavier, lighter; *o*
*y* older, younger; *+* *-* faster, slower; *n* the show's next step; *s*
start, as the start button (after an e-stop, or in a show's idle); space
or *q* soft stop.

With a gpio section in the puppet file (*ambler-puppet*(5), docs/gpio.md):
an e-stop that trips cuts torque on every servo within a control cycle and
the run waits, torque off, until the line is released and a start is given
(start button or *s*), then starts softly from the present pose; a run
whose e-stop is tripped at its start does not start (exit status 4). The
start button (debounced) starts a show from its idle, else skips to its
next step. The servo-power relay is on only after the servos answered,
and off on stop, e-stop and exit; the status LED blinks slowly (idle), is
on (running), blinks fast (fault) or flashes twice a second (e-stop). The
events file records trips, releases, presses, the relay and the LED.

Signals: SIGINT, SIGTERM, a closed terminal's SIGHUP and the others that
would end the process stop softly; a second SIGINT or SIGTERM cuts torque at
once. Without a controlling terminal (a service, *systemctl reload*), SIGHUP
reloads the puppet file instead: read and checked whole, a valid one takes
effect at the show's next step with that step's transition; an invalid one
is reported, problem by problem, and the show goes on untouched.

## ambler validate

*ambler validate* _PUPPET_ [*--motions* _DIR_]

Check the puppet file, its shows and every file it includes, and the presets
and gait parameters they name against the motion library. Every problem is
printed on standard output, one a line, as _FILE_:_LINE_:_COL_: _MESSAGE_
(the checks of the puppet as a whole run once its keys read without a
problem); the exit status is 3 when there is any. *ambler run* refuses a file this refuses.

*--motions* _DIR_
	Motion library (default: the shipped one).

## ambler check

*ambler check* _RECORDING_ *--puppet* _PUPPET_ [_OPTIONS_]

Judge a recording of *ambler run*: every goal inside the calibrated range,
every step within the velocity and acceleration limits, cycle timing,
stalls, tracking of goal by present position, continuity through parameter
changes (from the events and from the goals themselves), soft start from the
positions read before torque-on, no faults (from the events and from missed
reads), every e-stop's torque off on the bus within a control cycle of
its trip with no restart before its release and a start; and, with *--against*, the largest deviation per servo from a
reference recording in goals and present positions, and its events. Exit status 0 only
when everything holds, 1 when a check fails.

*--puppet* _FILE_
	The puppet the recording was made with (required).

*--events* _FILE_
	Events file (default: _RECORDING_ with .events.csv).

*--against* _REFERENCE_
	Compare with a reference recording.

*--tolerance* _TICKS_
	Allowed goal deviation from the reference (default 2).

*--tracking* _TICKS_
	Allowed tracking error after the response delay (default 80).

*--timing* _FRACTION_
	Allowed p99 period error, as a fraction of the period (default 0.25).

*--stall* _PERIODS_
	Longest allowed gap between two cycles of a real-time run, in control
	periods (default 2); a longer gap fails the timing check and is named
	with the time it came. Not judged on a run made with *--no-realtime*.

*--present-tolerance* _TICKS_
	Allowed deviation of present positions from the reference (default 2).

*--event-tolerance* _S_
	Allowed deviation of an event's time from the reference's (default two
	control periods).

*--rate* _HZ_
	Control rate, 1..2000 (default: from the recording's events).

*--allow-faults*
	Recorded servo faults do not fail the check.

*--no-events*
	Judge a recording that has no events file (faults, clamps and changes
	then go unjudged).

*--json*
	Print the report as JSON.

*--plot* _FILE.svg_
	Draw commanded (solid) and present (dashed) positions.

*--plot-servos* _A,B,..._
	Servos to draw, at most 8 (default: the first four).

## ambler calibrate

*ambler calibrate* _PUPPET_ *--joint* _LABEL_ [_OPTIONS_]

Build a servo's calibration table on the real puppet: its torque goes off,
you move the joint to each marked angle and press Enter, and ambler reads the
servo's present position. The new table replaces the servo's calibration in
the puppet file; every other line, comments included, stays. The file is
only written when the result loads and checks. At each prompt Enter takes
the reading, *s* skips the angle, *q* quits without writing.

*--joint* _LABEL_
	The servo: its joint name or name: label.

*--angles* _A,B,..._
	Angles to measure, degrees (default: the table's own).

*--bus* sim|_PORT_
	The bus (default: the puppet file's).

*-o*, *--output* _FILE_
	Write there instead of _PUPPET_.

*--sim-offset* _TICKS_
	Simulated bus: the servo sits _TICKS_ away from where the present table
	puts each angle (a re-mounted horn).

## ambler angles

*ambler angles* [_OPTIONS_] [_gait parameters_]

Print one row per time step: t\_s, then the 16 joint angles in degrees
(lf.shoulder .. lh.fetlock, then rf.\* and rh.\*), relative to the neutral
pose (*ambler-motion*(5)).

*--from* _T_
	First time, seconds (default 0; at most 1e6).

*--to* _T_
	Last time, seconds (default 2; at most 1e6).

*--step* _DT_
	Time step, seconds (default 0.01; at most 10^7 rows).

*--format* csv|table
	Output format.

*--plot* _FILE.svg_
	Also draw the joint curves as an SVG chart.

## ambler render

*ambler render* [*--shape* _NAME_|_FILE_] [_gait parameters_] [_OPTIONS_] *-o* _OUT.svg_

*ambler render* ... *--frames* _DIR_

Draw the synthesized gait on a shape as a point-light display: an animated
SVG that plays in a browser, or numbered still SVG frames for video tools.
Points are coloured as in the thesis: left blue, right red, centre purple.
The trunk is carried level at the height that keeps the lowest stance foot
on the ground line.

*--shape* _S_
	Shipped preset or shape file (default horse). The motion examples are
	retargeted onto it from the shape each was made on: the stance feet
	stay on its ground.

*--raw*
	Play the examples' angles as recorded, not retargeted.

*--duration* _S_
	Seconds of motion (default 4; at most 600).

*--strides* _N_
	Instead: _N_ strides of the starting gait, so the animation loops
	seamlessly.

*--fps* _N_
	Frames per second (default 30, 1..120).

*--bones*
	Draw the bones as well as the joints.

*--parts* fore|hind|all
	Only the fore or hind legs (default all).

*--trails*
	Draw each toe's path (relative to the body).

*--view* right|left
	The side the viewer stands on (default right).

*--width* _PX_
	Picture width in pixels (default 800).

*-o*, *--output* _FILE_
	The animated SVG.

*--frames* _DIR_
	Write _DIR_/frame-00000.svg ... instead (_DIR_ is created; frames left
	there by a longer render are removed).

## ambler analyze

*ambler analyze* [*--shape* _NAME_|_FILE_] [_gait parameters_] [_OPTIONS_]

Play one stride of the synthesized gait on a shape (forward kinematics,
rigid level trunk) and print, per leg: duty factor, strike and lift phase,
stride length, body speed, how far the toe rises during contact, swing
clearance and slip; and the body height that keeps the stance feet on the
ground.

*--shape* _S_
	Shipped preset or shape file (default horse). The motion examples are
	retargeted onto it from the shape each was made on: the stance feet
	stay on its ground.

*--raw*
	Play the examples' angles as recorded, not retargeted.

*--at* _T_
	Analyse the stride that starts at time _T_, seconds (default 0; at most
	1e6; use it after *--change*); while a change is under way, the whole
	stride of the parameters at _T_, held.

*--samples* _N_
	Poses per stride (default 400).

*--contact-tol* _M_
	Contact tolerance, metres (default 0.2 % of the mean leg length).

*--plot* _FILE.svg_
	Draw the toe heights over the stride.

## ambler shape

*ambler shape list*++
*ambler shape show* _NAME_|_FILE_++
*ambler shape mirror* _IN_ *--from* left|right *-o* _OUT_++
*ambler shape scale* _IN_ *--factor* _F_ *-o* _OUT_++
*ambler shape import-thesis* _FILE_ [*--scale* _M_] *-o* _OUT_++
*ambler shape import-bvh* _FILE_ [*--map* _MAP_] [*--frame* _N_] [*--name* _NAME_] [*--mirror* left|right] *-o* _OUT_

Creature shapes: joint positions in metres, x forward, y up, z to the
animal's left. _NAME_ is a shipped preset; anything with a '/' or ending in
.shape is a file.

*list*
	The shipped presets with their withers height and source.

*show*
	Points, bone lengths and rest rotations.

*mirror*
	Copy one side's legs onto the other (*--from* the side to copy).

*scale*
	Multiply every coordinate by *--factor* _F_ (> 0).

*import-thesis*
	Read the thesis's shape text file; ambler (x,y,z) = (tz,ty,tx) \* _M_,
	_M_ metres per thesis unit (*--scale*, default 0.1).

*import-bvh*
	A shape from a BVH skeleton: its rest pose, or *--frame* _N_ (from 0);
	*--map* _MAP_ says which BVH joints are which points (default: the
	shipped map that fits the capture's joint names); *--name* names the
	shape. The sides need not be mirror images: the shape is centred on
	the legs, and the asymmetry (right against left, per bone) is
	reported; *--mirror* left|right copies that side's legs onto the other.

*-o*, *--output* _OUT_
	File to write (native format).

## ambler fit

*ambler fit* _SAMPLES.csv_ *--gait* _G_ *--trait* _T_[,_T_...] *-o* _OUT_ [_OPTIONS_]++
*ambler fit* *--bvh* _FILE_ [*--frames* _A_:_B_ *--cycles* _N_] [*--map* _MAP_] *--gait* _G_ *--trait* _T_... *-o* _OUT_

Fit a motion example (*ambler-motion*(5)) to one or more whole cycles of
sampled joint angles. _SAMPLES.csv_: a header row naming a time column (t\_s)
and joint columns (lf.shoulder ... rh.fetlock, degrees relative to the
neutral pose), then rows. Joints without a column are reported and left at
the neutral pose.

*--gait* walk|trot|run
	The example's gait.

*--trait* _T_[,_T_...]
	light, heavy, young, old, or _AXIS_=_LABEL_:low|high.

*--harmonics* _K_
	Fourier harmonics (default 8, at most 32; for a whole BVH clip, chosen
	by leave-one-stride-out cross-validation).

*--cycles* _N_
	The samples span _N_ whole strides (default 1).

*--period* _S_
	Stride period in seconds (instead of *--cycles*).

*--right-offset* _P_
	Make the right side from the left shifted by _P_.

*--max-rms* _DEG_
	Refuse a fit with a larger RMS residual (default 1.0; for a whole BVH
	clip, each joint's stride-to-stride variation, the noise floor).

*--force*
	Write the example even above *--max-rms*.

*--bvh* _FILE_
	Take the samples from motion capture: each mapped joint's sagittal
	rotation per frame. Without *--frames*, *--cycles* or *--period* the
	whole clip is used: the strides are found from the left hind foot's
	touch-downs, cut, resampled, averaged and fitted, and the fit residual
	and the stride-to-stride variation are reported separately.

*--frames* _A_:_B_
	Frames _A_ .. _B_-1 (whole strides; default all).

*--map* _MAP_
	BVH joints to ambler points (default: the shipped map that fits the
	capture's joint names, said on standard error).

*-o*, *--output* _OUT_
	File to write.

## ambler import-thesis

*ambler import-thesis* *--gait* _G_ *--trait* _T_[,_T_...] _FILE_ *-o* _OUT_

Convert a motion file in the thesis's format (gaitSpeed, sideShift, per
joint amp, phase, bias\_init, t\_shift, bias\_fix, scalar\_fix, Ts) into a
native example. The right side is the left shifted by sideShift.

*--gait* walk|trot|run
	The example's gait.

*--trait* _T_[,_T_...]
	light, heavy, young, old, or _AXIS_=_LABEL_:low|high.

*--npts* _N_
	The thesis's Npts (default gaitSpeed/(24 Ts), the only value under which
	the example repeats every stride).

*--shoulder-blade-offset* _DEG_
	As the thesis's shldBladeOffset (default 0).

*-o*, *--output* _OUT_
	File to write.

## ambler sim

*ambler sim* [_OPTIONS_]++
*ambler sim --drive* _D_ _PUPPET_ [*--pace*] [*--fault* _SPEC_] [*--duration* _S_]

Run a chain of simulated servos on a pseudo-terminal. The first line of
output is the terminal's path; open it like a serial port
(*ambler scan --port* _PATH_, or a vendor SDK). Serves until SIGINT or SIGTERM.
With *--drive*, simulate the drive _PUPPET_ names instead (its bus.protocol,
e.g. a Pololu Maestro), with _PUPPET_'s servos, for *ambler run* _PUPPET_
*--bus* _PATH_.

*--drive* _D_
	The simulated device of drive _D_ (see *ambler backends*) for the servos
	of _PUPPET_, whose bus.protocol _D_ must be. Its faults (*--fault*) are
	the drive's own: for a Maestro noreply, late=_DUR_, error[=_BITS_] and
	reset, each with an optional @_TIME_; for modbus-rtu
	_UNIT_:noreply|crc|exception=_CODE_|slow=_DELAY_|alarm=_BITS_[@_T_]
	(_UNIT_ 1..247 or all; exception 2 is illegal data address, 4 slave
	device failure), and *--pace* holds each reply until an RS-485 wire at
	bus.baud would deliver it (docs/drives.md). *--protocol*,
	*--model*, *--ids*, *--baud*, *--echo*, *--record* and *--seed* do not
	apply.

SIGUSR1 unplugs the adapter (the pty is closed, the servos run on); SIGUSR2
plugs it in again on a new pty, whose path is the next line of output.

*--protocol* _P_
	dxl2, dxl1, scs or sts (default: the model's).

*--model* _M_
	xl430, xm430, ax12, sts3215, scs0009 (default: the protocol's first;
	xl430 when neither is given).

*--ids* _LIST_
	Servo ids, e.g. 1-12 or 1,3,5-8, each once (default 1-12).

*--baud* _B_
	Baud rate, 1200..20000000 (default 1000000).

*--pace*
	Send and receive at the pace the baud rate allows, with each servo's
	return delay.

*--echo*
	Echo every byte the host sends back to it before any reply, as a
	half-duplex adapter without echo cancelling does.

*--fault* _SPEC_
	Misbehave on purpose (repeatable), e.g. 3:noreply, all:bitflip=0.001,
	5:overload@2.0s, 7:vanish@1.5s, 2:late=3ms, 4:crc, drop=0.01,
	3:overtemp=90, undervolt=5.5@10s. A fault for a servo not in the
	chain, or with probability 0, is refused.

*--record* _FILE_
	Log the traffic as CSV (t\_s,dir,bytes).

*--duration* _S_
	Stop after _S_ seconds (at most 3.2e7, a year).

*--seed* _N_
	Seed of the random faults.

## ambler status

*ambler status* _PUPPET_ [*--status-file* _PATH_] [*--json*]

What the run of _PUPPET_ (an *ambler run*, e.g. the service
*ambler@NAME*) is doing, from the status file it keeps: the show and its
step, state, what holds the puppet (the e-stop, a recovery's next try, a
lost adapter), uptime, gait time, rate, faults, clamps and missed reads, and
per servo the last temperature read (when the puppet reads health), errors
and missed reads. It looks in $RUNTIME\_DIRECTORY, $XDG\_RUNTIME\_DIR/ambler,
/run/ambler/_NAME_ (the service ambler@_NAME_, _NAME_ the puppet file's
name without its extension) and /run/ambler. A run that is over, whose process is gone, or whose file
has not changed for 5 s is "not running since" the file's last update.
Exit status 0 running, 1 not running, 3 a status file that cannot be read.

*--status-file* _PATH_
	Read that file (as given to *ambler run --status-file*); _PUPPET_ may
	then be left out.

*--json*
	One JSON object: running, why, pid, puppet, state, show, step,
	started, updated, uptime\_s, gait\_t\_s, cycles, rate\_hz, faults,
	clamps, missed\_reads, exit, and servos (id, label, temp\_c, errors,
	missed\_reads, lost).

## ambler backends

*ambler backends*

List the drive backends of this build, one per bus.protocol (dxl2, dxl1,
scs, sts, maestro, ...): version, what a tick is, what each can do
(sync-write, present, fast-sync-read, torque, hwerr, present-estimate, sim),
and for a backend left out of the build, why. *ambler --version* lists them
too.

## ambler ports

*ambler ports* [*--json*] [*--fix-latency*]

List the serial ports (ttyUSB, ttyACM, ttyAMA, ttyS with a UART, ...) from
sysfs, one a line: path, USB vendor:product, serial number, driver, FTDI
latency timer and description. A latency timer above 1 ms is flagged on
standard error with its fix: every reply waits up to that long in the
adapter.

*--json*
	An array of objects: port, driver, description, usb, serial,
	interface, latency\_timer\_ms, latency\_ok.

*--fix-latency*
	Set every FTDI latency timer above 1 ms to 1 ms through sysfs (root;
	until the adapter is replugged). Where that is not permitted, say how:
	the udev rule 60-ambler-serial.rules (see FILES) does it for good at
	every plug-in. Exit status 4 when a timer could not be set.

## ambler scan

*ambler scan* *--port* _PATH_ *--protocol* _P_ [_OPTIONS_]

Ping every id and list the servos that answer, with their model. _PATH_ is
a serial device (a path or a USB identity, see PORT NAMES) or the
pseudo-terminal of *ambler sim*.

*--port* _PATH_
	Device to open.

*--protocol* _P_
	dxl2, dxl1, scs or sts.

*--baud* _B_
	Baud rate, 1200..20000000 (default 1000000).

*--ids* _A-B_
	Ids to try, within the protocol's (default: all of them).

*--transport* _T_
	pty (termios) or serial (libserialport); default serial when built with
	libserialport, else pty, for every path, pseudo-terminals included.

*--margin-us* _US_
	Added to every reply timeout (default: the transport's; for serial, the
	adapter's latency timer plus 1 ms where sysfs has it).

*--all-bauds*
	Try every standard rate of the protocol (its factory rate first), not
	just --baud; each servo found is listed with the rate it answered at.

*--echo* _E_
	auto, on or off: whether the adapter echoes what it sends. auto
	(default) finds out from the first ping; the echo is matched byte for
	byte and dropped.

## ambler bench

*ambler bench* [*--json*] [*--quick*] [*--only* _SECTION_] [*--wire-target* _F_]

Measure speed; every figure is measured in this run, with its baseline.
Sections: core, bus, run, modbus (12 Modbus RTU drives at 115200 and
1000000 bps against the wire limit of the transactions used).

*--json*
	Machine-readable output.

*--quick*
	Shorter runs (less precise).

*--only* _SECTION_
	Run one section.

*--wire-target* _F_
	The fraction of the wire limit that the bus section's cycles over the
	real transport must reach (default 0.95; 0: no target). A figure below
	it is named on stderr and the command exits 1, after printing every
	figure.

# GAIT PARAMETERS

Shared by every command that plays a gait (*run*, *angles*, *render*,
*analyze*). In a puppet's presets they are written without the dashes.

*--motions* _DIR_
	Motion library (default: the shipped one; *ambler-motion*(5)).

*--gait* walk|trot|run|_G_
	Gait type, _G_ in 0..2 (0 walk, 1 trot, 2 run; in between blends).

*--weight* _W_
	\-50 (light) .. 50 (heavy), default 0.

*--age* _A_
	\-50 (young) .. 50 (old), default 0.

*--trait* _AXIS_=_V_
	Any other trait axis of the library, -50 .. 50.

*--speed* auto|locked
	Period from the traits, or the locked periods below.

*--period-walk* _S_, *--period-trot* _S_, *--period-run* _S_
	Locked stride period of each gait, seconds.

*--speed-multiplier* _X_
	Divides the stride period (default 1).

*--change* _T_:_NAME_=_VALUE_[/_RAMP\_S_]
	At time _T_, move parameter _NAME_ (gait, weight, age, speed,
	speed-multiplier, ...) to _VALUE_ over _RAMP\_S_ seconds, e.g.
	2:gait=run/1.5; repeatable.

*--ramp* _S_
	Default transition time of a change (0.5; at least 0.1).

*--speed-mps* _V_
	Body speed, m/s: the gait and stride period for the creature's size
	(Froude number, with hysteresis between gaits; needs the shape); also
	*--change* _T_:speed-mps=_V_.

*--shape* _S_
	The creature (shipped preset or shape file) whose size sets the gait for
	*--speed-mps*, and onto which the motion examples are retargeted (*run*,
	*angles*; *render* and *analyze* take their own *--shape*).

*--raw*
	With *--shape*: the examples' angles as recorded, not retargeted.

Every parameter change slews from the present value, so no change makes the
pose jump.

# OPTION VALUES

Option values follow one rule per kind of value, whichever command takes
it. A number is the whole argument (no blanks, nothing after it) and finite;
whole numbers are decimal or 0x hexadecimal, never octal (010 is ten), as in
every file ambler reads. Baud rates are 1200..20000000; servo ids lie within
the protocol's (0..252 on dxl2, 0..253 on the others) and each is given once;
control rates are 1..2000 Hz; a run or a served chain lasts at most 3.2e7 s,
a year; times on the gait's clock are at most 1e6 s (*--from*, *--to*,
*--at*, *--change* _T_, *--ramp*); *angles* prints at most 10^7 rows. A value
out of its bounds, or a name that is not there, is a usage error (exit
status 2) whose message names the option and the value and lists or bounds
what is valid.

# PORT NAMES

Wherever a port is given (a puppet file's bus.port, *run --bus*,
*scan --port*, *calibrate --bus*) it is a device path or a USB identity,
which finds the adapter whatever /dev node it got this time:

*usb:*_VID_*:*_PID_[*:*_N_]
	The adapter with that USB vendor and product id (hexadecimal, as
	*ambler ports* shows them, e.g. usb:0403:6014); _N_, the USB interface
	of a chip with several ports. Two adapters that match are an error
	naming both.

*usb-serial:*_SERIAL_[*:*_N_]
	The adapter with that USB serial number (e.g. usb-serial:FT4TFDA1).

A port that does not open is reported naming it, exit status 4: permission
denied (with the group to join), port busy, no such port or no adapter with
that identity (with the serial ports there are), more than one adapter with
that identity, not a serial port. When the port opens but no servo answers,
*run*, *scan* and *calibrate* name the port, protocol and baud rate and
suggest *ambler scan --all-bauds*.

# ENVIRONMENT

*AMBLER\_DATA\_DIR*
	A data directory searched first: its motions/, shapes/ and maps/ stand
	in for the shipped ones, each on its own.

*AMBLER\_SYSFS\_ROOT*, *AMBLER\_DEV\_ROOT*
	Stand in for /sys and /dev when ports are listed and identities
	looked up; for tests.

*NOTIFY\_SOCKET*, *WATCHDOG\_USEC*, *WATCHDOG\_PID*
	Set by systemd: where *ambler run* sends its notifications, and the
	watchdog it pings (only when WATCHDOG\_PID is unset or its own).

*JOURNAL\_STREAM*
	Set by systemd when standard error is the journal: every line gets
	its syslog priority.

*RUNTIME\_DIRECTORY*, *XDG\_RUNTIME\_DIR*
	Where the status file of a run is kept (see *ambler status*).

*ROS\_DOMAIN\_ID*
	The ROS 2 domain of *ambler run --ros2* when the puppet file gives
	none, 0..232 (default 0).

# FILES

_PREFIX_/share/ambler/motions/
	The shipped motion library.

_PREFIX_/share/ambler/shapes/, _PREFIX_/share/ambler/maps/
	Creature shapes and the BVH map.

/usr/lib/udev/rules.d/60-ambler-serial.rules
	Serial adapters in group dialout; FTDI latency timer at 1 ms.

/usr/lib/systemd/system/ambler@.service
	A puppet as a service: *systemctl enable --now ambler@horse* plays
	/etc/ambler/horse.yaml with the options AMBLER\_ARGS of
	/etc/default/ambler-horse (e.g. AMBLER\_ARGS="--show day"; by default
	*--duration 0*, until stopped).

/run/ambler/_NAME_/, $XDG\_RUNTIME\_DIR/ambler/
	Status files of running puppets, _NAME_-_HASH_.status.

# EXIT STATUS

*0*
	Success.

*1*
	A failed result: a check that does not hold, a refused fit.

*2*
	Bad command line.

*3*
	A malformed or unreadable input file.

*4*
	A device, port or bus failure, or an output file that cannot be written;
	for *ambler run* also any fault in the run.

The unit *ambler@.service* restarts a run that ended with 4 (or was
killed, or stopped pinging its watchdog), not one that ended with 2 or 3:
a restart cannot fix a bad command line or puppet file.

# SEE ALSO

*ambler-puppet*(5), *ambler-motion*(5), *udev*(7), *systemd.service*(5), *sd\_notify*(3)
