"""Imitations of what cannot exist on a test machine, at the level of its real protocol, for the
tests and the benchmarks alike: an SDH2 firmware byte for byte (served over a pty or TCP), a
ROS 2 robot as rmw_zenoh shows one, a Foxglove client as the app connects, and recordings in
real datasets' layouts (NinaPro DB1, the long-term armband dataset). Not installed with the
package; imports ``common`` and the services' pure parts."""
