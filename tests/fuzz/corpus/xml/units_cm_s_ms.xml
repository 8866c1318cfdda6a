<?xml version="1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Velocity" ID="1900">
<DataType> NDDT(Node data)</DataType>
<DeptVar Name="Velocity" Unit="cm/s"/>
<NumberOfComponents>   3</NumberOfComponents>
<NumberOfIndpVariables>   2</NumberOfIndpVariables>
<IndpVar Name="Time" Unit="ms"/>
<IndpVar Name="Normalized thickness" Unit=""/>
<Blocks>
<NumberOfBlocks>   2</NumberOfBlocks>
<Block Index="1">
<IndpVar Name="Time" Value="0.000000" Unit="ms"/>
/>
<IndpVar Name="Normalized thickness" Value="-1.000000" Unit=""/>
/>
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<NodeData ID="11"><DeptValues> 0 0 0 </DeptValues></NodeData>
<NodeData ID="22"><DeptValues> 1e30 0 0 </DeptValues></NodeData>
</Data>
</Block>
<Block Index="2">
<IndpVar Name="Time" Value="0.000000" Unit="ms"/>
/>
<IndpVar Name="Normalized thickness" Value="1.000000" Unit=""/>
/>
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<NodeData ID="11"><DeptValues> 1 0 0 </DeptValues></NodeData>
<NodeData ID="22"><DeptValues> 1e30 0 0 </DeptValues></NodeData>
</Data>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
