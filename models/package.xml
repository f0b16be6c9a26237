<?xml version="1.0"?>
<package format="2">
  <name>drake_geomp</name>
  <version>0.1.0</version>
  <description>Robot models of drake_geomp: swimmers, kinematic snakes, a differential-drive car and Cassie.</description>
  <maintainer email="maintainers@drake-geomp.invalid">drake_geomp maintainers</maintainer>
  <license>BSD-3-Clause</license>
</package>
