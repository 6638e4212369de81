# SPDX-License-Identifier: GPL-2.0-only OR BSD-2-Clause
%YAML 1.2
---
$id: http://devicetree.org/schemas/iio/imu/adi,adxc1500.yaml#
$schema: http://devicetree.org/meta-schemas/core.yaml#

title: Analog Devices ADXC1500/ADXC1501 yaw gyroscope and accelerometer

maintainers:
  - tilt project <tilt@example.invalid>

description: |
  Automotive combo sensors for ESC and EPB modules: a yaw rate gyroscope, a
  two-axis (ADXC1500) or three-axis (ADXC1501) accelerometer and a
  temperature sensor, on an SPI link of 32-bit CRC-protected frames in SPI
  mode 3. The part pulses its data-ready output (DRDY) once per sample.

properties:
  compatible:
    enum:
      - adi,adxc1500
      - adi,adxc1501

  reg:
    maxItems: 1

  interrupts:
    maxItems: 1
    description: |
      The data-ready (DRDY) output. The driver sets the polarity of the pin
      from the trigger type: IRQ_TYPE_EDGE_FALLING or IRQ_TYPE_LEVEL_LOW
      selects active low, anything else active high.

  spi-max-frequency:
    maximum: 8000000

  spi-cpol: true

  spi-cpha: true

  vdd-supply:
    description: Regulator that powers the part.

  reset-gpios:
    maxItems: 1
    description: Active-low reset input (RST), pulsed at probe.

  mount-matrix:
    description: An optional 3x3 mounting rotation matrix.

  label:
    description: Unique name to identify the sensor, such as its place in the car.

required:
  - compatible
  - reg
  - interrupts
  - spi-cpol
  - spi-cpha

allOf:
  - $ref: /schemas/spi/spi-peripheral-props.yaml#

unevaluatedProperties: false

examples:
  - |
    #include <dt-bindings/gpio/gpio.h>
    #include <dt-bindings/interrupt-controller/irq.h>
    spi {
        #address-cells = <1>;
        #size-cells = <0>;

        imu@0 {
            compatible = "adi,adxc1501";
            reg = <0>;
            spi-max-frequency = <4000000>;
            spi-cpol;
            spi-cpha;
            interrupt-parent = <&gpio>;
            interrupts = <25 IRQ_TYPE_EDGE_RISING>;
            vdd-supply = <&vdd_3v3>;
            reset-gpios = <&gpio 24 GPIO_ACTIVE_LOW>;
            mount-matrix = "1", "0", "0",
                           "0", "1", "0",
                           "0", "0", "1";
            label = "chassis";
        };
    };
