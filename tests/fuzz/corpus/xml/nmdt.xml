<?xml version="1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Pressure" ID="5000">
<DataType> NMDT(Non-mesh data)</DataType>
<DeptVar Name="Pressure" Unit="MPa"/>
<NumberOfComponents>   1</NumberOfComponents>
<NumberOfIndpVariables>   1</NumberOfIndpVariables>
<Blocks>
<NumberOfBlocks>   2</NumberOfBlocks>
<Block Index="1">
<IndpVar Name="Time" Value="0.1" Unit="s"/>
<DeptValues> 12.5 </DeptValues>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
