<?xml version="1.0"?>
<info>
	<name>metrack-distances</name>
	<type>Distances</type>
	<channel_count>2</channel_count>
	<channel_format>float32</channel_format>
	<source_id>rig</source_id>
	<nominal_srate>93.75</nominal_srate>
	<version>1.1000000000000001</version>
	<created_at>1234.5</created_at>
	