<?xml version="1.0" encoding="windows-1252"?>
<!-- c ° -->
<MoldflowXMLDocument>
<HEADER><NAME> W</NAME></HEADER>
<Dataset Name="Frozen layer fraction" ID="1700">
<DataType> ELDT(Element data)</DataType>
<DeptVar Name="Frozen layer fraction" Unit=""/>
<NumberOfComponents>   1</NumberOfComponents>
<NumberOfIndpVariables>   1</NumberOfIndpVariables>
<IndpVar Name="Time" Unit="s"/>
<Blocks>
<NumberOfBlocks>   2</NumberOfBlocks>
<Block Index="1">
<IndpVar Name="Time" Value="0.5" Unit="s"/>
/>
<NumberOfDependentVariables>   1</NumberOfDependentVariables>
<Data>
<ElementData ID="901"><DeptValues> 0.2 </DeptValues></ElementData>
</Data>
</Block>
</Blocks>
</Dataset>
</MoldflowXMLDocument>
