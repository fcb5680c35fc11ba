<?xml version="1.0"?>
<!-- a comment with <link> inside -->
<!DOCTYPE robot>
<robot name="c"><link name="base"><![CDATA[ <joint> ]]></link></robot>