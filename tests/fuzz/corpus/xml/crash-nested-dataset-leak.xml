<?xml version="1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Velocity" ID="1900">
<DataType> NDDT(Node data)</DataType>
<DeptVar Name="Velocity" Unit="m/s"/>
<NumberOfComponents>   3</NumberOfComponents>
<NumberOfIndpVariables>   2</NumberOfIndpVariables>
<IndpVar Name="Time" Unit="s"/>
<Blocks>
<NumberOfBlocks>  1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Velocity" ID="1900">
<DataType> NDDT(Node data)</DataType>
<DeptVar Name="Velocity" Unit="m/s"/>
<NumberOfComponents>   3</NumberOfComponents>
<NumberOfIndpVariables>   2</NumberOfIndpVariables>
<IndpVar Name="Time" Unit="s"/>
<Blocks>
<NumberOfBlocks>   2</NumberOfBlocks>
<Block Index="1">
<IndpVar Name="Time" Value="0.5" Unit="s"/>
/>
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<NodeData ID="11"><DeptValues> 0 1 0 </DeptValues></NodeData>
<NodeData ID="22"><DeptValues> 0 2 0 </DeptValues></NodeData>
</Data>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
 2</NumberOfBlocks>
<Block Index="1">
<IndpVar Name="Time" Value="0.5" Unit="s"/>
/>
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<NodeData ID="11"><DeptValues> 0 1 0 </DeptValues></NodeData>
<NodeData ID="22"><DeptValues> 0 2 0 </DeptValues></NodeData>
</Data>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
