<?xml version="1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Fill time" ID="1610">
<DataType> NDDT(Node data)</DataType>
<DeptVar Name="Fill time" Unit="s"/>
<NumberOfComponents>   1</NumberOfComponents>
<NumberOfIndpVariables>   0</NumberOfIndpVariables>
<Blocks>
<NumberOfBlocks>   2</NumberOfBlocks>
<Block Index="1">
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<NodeData ID="11"><DeptValues> 0 </DeptValues></NodeData>
<NodeData ID="22"><DeptValues> 1.25e-01 </DeptValues></NodeData>
</Data>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
