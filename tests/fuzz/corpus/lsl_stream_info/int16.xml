<?xml version="1.0"?>
<info>
	<name>metrack-distances</name>
	<type>Distances</type>
	<channel_count>2</channel_count>
	<channel_format>int16</channel_format>
	<source_id>rig</source_id>
	<nominal_srate>93.75</nominal_srate>
	<version>1.1000000000000001</version>
	<created_at>1234.5</created_at>
	<uid>0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0</uid>
	<session_id>default</session_id>
	<hostname>lab</hostname>
	<v4address />
	<v4data_port>16573</v4data_port>
	<v4service_port>16572</v4service_port>
	<v6address />
	<v6data_port>0</v6data_port>
	<v6service_port>0</v6service_port>
	<desc></desc>
</info>
