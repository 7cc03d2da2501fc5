# pyvisa-sim model of the rig's two Keithley 2010 digital multimeters (DC voltage), used by
# spongemem's tests and by the simulated bench (`backend = "simulated"` in a rig config) through
# pyvisa's "@sim" backend:  pyvisa.ResourceManager("<this file>@sim").
#
# The multimeters answer the SCPI commands PyMeasure's Keithley2000 driver sends for DC volts
# (*IDN?, :CONF:VOLT:DC, the range and NPLC settings, :READ?, SYST:ERR?).  The reading itself is
# the property "voltage": the simulated bench sets it with the simulator-only command
# "SIM:VOLT <value in V>" before every :READ?, from the force its model sponge exerts on the
# sensor.  Unknown commands get no answer (a query then times out) and queue an error, as on
# the instrument.  GPIB0::30::INSTR is a multimeter that never answers (fault injection: an
# instrument that stops answering).
spec: "1.1"
devices:
  keithley2010:
    eom:
      GPIB INSTR:
        q: "\n"
        r: "\n"
    error:
      error_queue:
        - q: "SYST:ERR?"
          default: '0,"No error"'
          command_error: '-113,"Undefined header"'
    dialogues:
      - q: "*IDN?"
        r: "KEITHLEY INSTRUMENTS INC.,MODEL 2010,0000000,A17  /A02 (pyvisa-sim model)"
      - q: "*CLS"
      - q: "*RST"
      - q: ":CONF:VOLT:DC"
      - q: ":CONF?"
        r: '"VOLT:DC"'
      - q: ":SENS:VOLT:RANG:AUTO 0"
    properties:
      voltage:
        default: 0.0
        getter:
          q: ":READ?"
          r: "{:+.9E}"
        setter:
          q: "SIM:VOLT {:s}"
        specs:
          type: float
      range:
        default: 10.0
        getter:
          q: ":SENS:VOLT:RANG?"
          r: "{:g}"
        setter:
          q: ":SENS:VOLT:RANG {:s}"
        specs:
          min: 0.0
          max: 1010.0
          type: float
      nplc:
        default: 1.0
        getter:
          q: ":SENS:VOLT:NPLC?"
          r: "{:g}"
        setter:
          q: ":SENS:VOLT:NPLC {:s}"
        specs:
          min: 0.01
          max: 10.0
          type: float
  silent:
    eom:
      GPIB INSTR:
        q: "\n"
        r: "\n"
resources:
  GPIB0::16::INSTR:
    device: keithley2010
  GPIB0::17::INSTR:
    device: keithley2010
  GPIB0::30::INSTR:
    device: silent
